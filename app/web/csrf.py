"""Cross-site request forgery protection of the HTML pages' forms.

Two checks on every unsafe request to the pages:

* **Where it comes from.** A browser names the page that sent a POST
  (``Origin``, else ``Referer``, and ``Sec-Fetch-Site``). A request whose
  origin is not this server's, or that the browser marks ``cross-site``, is
  refused (403).
* **A token in the form.** Every form carries ``csrf_token``, signed by this
  server (HMAC-SHA-256 over the time it was issued) and valid for
  :data:`TOKEN_LIFETIME_S`. A request from a browser (one that sends
  ``Origin`` or ``Sec-Fetch-Site``, as every current browser does on a POST)
  must carry a valid one. A client that is no browser cannot be forged into
  sending a request, so it needs none; it needs its API key like any other.

The signing secret is ``CATAPULT_SECRET_KEY`` when set (several servers, or
forms that survive a restart), else random per process.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import time
from urllib.parse import urlsplit

from fastapi import Request

from app.core.errors import Problem

FIELD = "csrf_token"
TOKEN_LIFETIME_S = 12 * 3600
UNSAFE_METHODS = {"POST", "PUT", "PATCH", "DELETE"}


def _secret(request: Request) -> bytes:
    state = request.app.state
    if getattr(state, "csrf_secret", None) is None:
        configured = request.app.state.settings.secret_key
        state.csrf_secret = configured.encode() if configured else secrets.token_bytes(32)
    return state.csrf_secret


def _signature(secret: bytes, issued: str) -> str:
    return hmac.new(secret, f"csrf:{issued}".encode(), hashlib.sha256).hexdigest()


def token(request: Request) -> str:
    """A fresh token for a form this request renders."""
    issued = str(int(time.time()))
    return f"{issued}.{_signature(_secret(request), issued)}"


def _valid(request: Request, presented: str) -> bool:
    issued, _, signature = presented.partition(".")
    if not issued.isdigit() or not hmac.compare_digest(signature, _signature(_secret(request), issued)):
        return False
    return 0 <= time.time() - int(issued) <= TOKEN_LIFETIME_S


def _own_host(request: Request) -> str:
    # The host, not the scheme: behind a proxy that ends TLS the server sees http for the browser's https.
    return request.headers.get("host", request.url.netloc).lower()


def _sender_host(request: Request) -> str | None:
    """The host (and port) of the page that sent the request, ``null`` for an opaque origin, None if unnamed."""
    origin = request.headers.get("origin")
    if origin == "null":
        return "null"
    sender = origin or request.headers.get("referer")
    return urlsplit(sender).netloc.lower() if sender else None


def forbidden(detail: str) -> Problem:
    return Problem(403, detail, slug="csrf", title="Cross-site request refused")


async def protect(request: Request) -> None:
    """Refuse an unsafe page request that another site sent, or a browser's without a valid form token."""
    if request.method not in UNSAFE_METHODS:
        return
    sender = _sender_host(request)
    if sender is not None and sender != _own_host(request):
        raise forbidden(f"a form posted from {sender} is refused: forms are accepted only from this site's own "
                        "pages")
    fetch_site = request.headers.get("sec-fetch-site")
    if fetch_site == "cross-site":
        raise forbidden("the browser marks this request cross-site: forms are accepted only from this site's pages")
    from_browser = "origin" in request.headers or fetch_site is not None
    presented = str((await request.form()).get(FIELD, ""))
    if (from_browser or presented) and not _valid(request, presented):
        raise forbidden("the form's csrf_token is missing, expired or not this server's: reload the page and submit "
                        "it again")
