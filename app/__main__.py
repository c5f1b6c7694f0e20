"""``python -m app [--host H] [--port P] [--workers N]``: upgrade the database, then serve with uvicorn.

``python -m app keys create --role engineer --name <label>`` makes an API key (see :mod:`app.keys_cli`).

Defaults come from the settings (HOST, PORT, DATABASE_URL,
CATAPULT_WORKER_PROCESSES ... in the environment).
"""

from __future__ import annotations

import argparse
import logging
import sys

from app import keys_cli
from app.core import auth, migrate
from app.core.config import Settings


def parse_args(settings: Settings, argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m app", description=__doc__.splitlines()[0])
    parser.add_argument("--host", default=settings.host, help=f"interface to bind (default {settings.host})")
    parser.add_argument("--port", type=int, default=settings.port, help=f"TCP port (default {settings.port})")
    parser.add_argument("--workers", type=int, default=settings.worker_processes,
                        help=f"solver processes, 0 = in-process (default {settings.worker_processes})")
    parser.add_argument("--log-level", default=settings.log_level, help=f"default {settings.log_level}")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    settings = Settings()
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["keys"]:
        parser = argparse.ArgumentParser(prog="python -m app")
        keys_cli.add_parser(parser.add_subparsers(dest="command", required=True))
        arguments = parser.parse_args(argv)
        sys.exit(arguments.run(arguments, settings))
    args = parse_args(settings, argv)
    settings = settings.model_copy(update={"host": args.host, "port": args.port, "worker_processes": args.workers,
                                           "log_level": args.log_level, "run_migrations": False})
    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    migrate.upgrade(settings.database_url)
    try:
        auth.refuse_open_network(settings.host, keys_cli.any_key_exists(settings))
    except auth.StartRefused as exc:
        print(f"python -m app: {exc}", file=sys.stderr)
        sys.exit(2)
    # Imported only to serve: the web app's modules take seconds to import, which a keys command or a refused
    # start need not wait for.
    import uvicorn

    from app.main import create_app

    uvicorn.run(create_app(settings), host=settings.host, port=settings.port, log_level=args.log_level.lower(),
                timeout_graceful_shutdown=10)


if __name__ == "__main__":
    main()
