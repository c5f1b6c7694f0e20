"""``HEAD`` on every ``GET`` route (RFC 9110 §9.3.2): the GET's status and headers, without the body.

FastAPI registers a ``GET`` route for GET alone, so HEAD was a 405 although
``Allow`` names it, and load balancers health-check with HEAD. This
middleware serves HEAD as the GET and drops the body it would have sent
(``Content-Length`` stays the GET's, as the RFC allows).
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send


class HeadAsGet:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD":
            await self.app(scope, receive, send)
            return

        async def send_without_body(message: Message) -> None:
            if message["type"] == "http.response.body":
                if message.get("more_body", False):
                    return                      # the rest of a streamed body: HEAD sends none of it
                message = {"type": "http.response.body", "body": b"", "more_body": False}
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, send_without_body)
