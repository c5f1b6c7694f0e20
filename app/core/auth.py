"""Who is asking: API keys, roles, and the principal of the request in hand.

A key is ``cpk_<key id>_<secret>``: the key id (public, shown in listings
and in every ``created_by``) finds the stored row, and the secret is checked
against its salted HMAC-SHA-256 digest. The secret holds 256 random bits from
:mod:`secrets`, so a fast keyed hash is enough (slow password hashes guard
guessable passwords; nobody guesses 256 bits), and each request pays
microseconds, not the hundreds of milliseconds a password hash costs.

The principal of a request lives in a context variable set by the central
authorisation dependency (:mod:`app.api.access`): the columns that record
who created a row read it as their default, and the catalogue uses it to
show a user's own cords.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import secrets
from contextvars import ContextVar
from dataclasses import dataclass
from enum import Enum

KEY_PREFIX = "cpk"
#: Cookie a browser keeps its key in (the login page sets it).
KEY_COOKIE = "catapult_key"
ANONYMOUS = "anonymous"
#: Bytes of randomness in a key's secret (256 bits).
SECRET_BYTES = 32


class Role(str, Enum):
    """What a key may do; each role may do everything the roles before it may."""

    VIEWER = "viewer"
    ENGINEER = "engineer"
    ADMIN = "admin"

    @property
    def rank(self) -> int:
        return list(Role).index(self)

    def allows(self, required: Role) -> bool:
        return self.rank >= required.rank


@dataclass(frozen=True)
class Principal:
    """The caller: a key (``key_id``, its ``name`` and ``role``) or, on an open server, anonymous."""

    key_id: str | None
    name: str
    role: Role

    @property
    def actor(self) -> str:
        """What ``created_by`` / ``deleted_by`` record: the key id, or ``anonymous``."""
        return self.key_id or ANONYMOUS


#: An open server (loopback, no keys): one local user who may do everything.
OPEN_PRINCIPAL = Principal(None, ANONYMOUS, Role.ADMIN)
#: Whoever has not been identified (code outside a request, a public route without a key): may only read.
NOBODY = Principal(None, ANONYMOUS, Role.VIEWER)
_current: ContextVar[Principal] = ContextVar("catapult_principal", default=NOBODY)


def current_principal() -> Principal:
    return _current.get()


def current_actor() -> str:
    """The ``created_by`` of a row written now (a column default)."""
    return _current.get().actor


def set_principal(principal: Principal) -> None:
    """Make ``principal`` the caller for the rest of this request (its task's context)."""
    _current.set(principal)


def owner(actor: str) -> Principal:
    """Whoever ``created_by`` names, for work done on their behalf later (a queued batch item)."""
    return NOBODY if actor == ANONYMOUS else Principal(actor, actor, Role.ENGINEER)


# -- keys --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class NewKey:
    """A freshly made key: ``secret_key`` is what the client sends; only ``salt`` and ``digest`` are stored."""

    key_id: str
    secret_key: str
    salt: str
    digest: str


def digest(salt_hex: str, secret: str) -> str:
    return hmac.new(bytes.fromhex(salt_hex), secret.encode("utf-8"), hashlib.sha256).hexdigest()


def new_key() -> NewKey:
    key_id = secrets.token_hex(6)
    secret = secrets.token_urlsafe(SECRET_BYTES)
    salt = secrets.token_hex(16)
    return NewKey(key_id, f"{KEY_PREFIX}_{key_id}_{secret}", salt, digest(salt, secret))


def split_key(presented: str) -> tuple[str, str] | None:
    """``(key id, secret)`` of a presented key, or None when it is not shaped like one of ours."""
    prefix, _, rest = presented.partition("_")
    key_id, _, secret = rest.partition("_")
    if prefix != KEY_PREFIX or len(key_id) != 12 or not secret:
        return None
    return key_id, secret


def matches(salt_hex: str, stored_digest: str, secret: str) -> bool:
    """Constant-time check of a presented secret against the stored digest."""
    return hmac.compare_digest(digest(salt_hex, secret), stored_digest)


# -- where the server listens ----------------------------------------------------------------------
def is_loopback(host: str) -> bool:
    """True for ``127.0.0.1`` (any 127/8), ``::1`` and ``localhost``: only this machine can connect."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


FIRST_KEY_HINT = ("create the first admin key with `python -m app keys create --role admin --name <label>` "
                  "(same DATABASE_URL; in Docker: `docker run --rm -v catapult-data:/data <image> python -m app keys "
                  "create --role admin --name <label>`), then start the server again and send the key as "
                  "`Authorization: Bearer <key>`")


class StartRefused(RuntimeError):
    """The server must not start as configured (it would be open to the network)."""


def refuse_open_network(host: str, keys_exist: bool) -> None:
    """Raise :class:`StartRefused` when ``host`` is reachable from other machines and no key exists."""
    if not keys_exist and not is_loopback(host):
        raise StartRefused(f"refusing to serve on {host}: no API key exists, so anyone who can reach this address "
                           f"could do anything. Either bind 127.0.0.1 (open, for one local user) or "
                           f"{FIRST_KEY_HINT}")
