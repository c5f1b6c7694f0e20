"""Packaging beyond pyproject.toml: the top-level ``migrations/`` ships in the wheel as ``app.migrations``.

The checkout keeps ``migrations/`` where Alembic's tools expect it (alembic.ini); an installed service finds
the same files as package data (app/core/migrate.py), so ``pip install .`` then ``catapult serve`` works from
an empty directory.
"""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["app*", "solver*", "catalog*"]), "app.migrations", "app.migrations.versions"],
    package_dir={"app.migrations": "migrations"},
)
