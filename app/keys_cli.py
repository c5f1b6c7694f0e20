"""``keys create --role engineer --name <label>``: make an API key and print it, once.

Also ``keys list`` (ids, names, roles; never the secrets) and ``keys revoke <id>``.
The key goes to the database ``DATABASE_URL`` names (upgraded first), the
same one the server reads. ``add_parser(subparsers)`` plugs the command into
a command-line program; :func:`run` carries it out.
"""

from __future__ import annotations

import argparse
import sys

from app.core import migrate
from app.core.auth import Role
from app.core.config import Settings
from app.core.db import create_db_engine, session_factory
from app.services import keys


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("keys", help="make, list and revoke API keys", description=__doc__.splitlines()[0])
    actions = parser.add_subparsers(dest="keys_action", required=True)
    create = actions.add_parser("create", help="make a key and print it (shown once)")
    create.add_argument("--role", required=True, choices=[role.value for role in Role],
                        help="viewer: read; engineer: designs, simulations, batches, own cords; admin: everything")
    create.add_argument("--name", required=True, help="a label saying whose key it is (up to 100 characters)")
    actions.add_parser("list", help="the keys: id, name, role, when made and revoked")
    revoke = actions.add_parser("revoke", help="revoke a key by its id")
    revoke.add_argument("key_id")
    parser.set_defaults(run=run)
    return parser


def run(args: argparse.Namespace, settings: Settings | None = None) -> int:
    settings = settings or Settings()
    migrate.upgrade(settings.database_url)
    engine = create_db_engine(settings.database_url)
    try:
        with session_factory(engine)() as session:
            if args.keys_action == "create":
                name = args.name.strip()
                if not name or len(name) > 100:
                    print("--name must hold 1 to 100 characters", file=sys.stderr)
                    return 2
                made = keys.create(session, Role(args.role), name)
                print(made["key"])
                print(f"key {made['id']} ({made['name']}, role {made['role']}) created; it is shown only this once. "
                      "Send it as: Authorization: Bearer <key>", file=sys.stderr)
            elif args.keys_action == "list":
                for row in keys.list_keys(session)["items"]:
                    revoked = f" revoked {row['revoked_at']:%Y-%m-%d %H:%M}" if row["revoked_at"] else ""
                    print(f"{row['id']}  {row['role']:<8}  {row['name']}  created {row['created_at']:%Y-%m-%d %H:%M}"
                          f"{revoked}")
            else:
                keys.revoke(session, args.key_id)
                print(f"key {args.key_id} revoked", file=sys.stderr)
    except Exception as exc:  # noqa: BLE001 - a CLI says what went wrong instead of a traceback
        detail = getattr(exc, "detail", None) or str(exc)
        print(f"keys {args.keys_action}: {detail}", file=sys.stderr)
        return 1
    finally:
        engine.dispose()
    return 0


def any_key_exists(settings: Settings) -> bool:
    """Whether the database ``settings`` name holds any API key (made or revoked)."""
    engine = create_db_engine(settings.database_url)
    try:
        with session_factory(engine)() as session:
            return keys.any_key_exists(session)
    finally:
        engine.dispose()
