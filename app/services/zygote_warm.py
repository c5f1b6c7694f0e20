"""Preloaded in the fork server when the pool warms up: builds the solver's functions there, once.

A module of its own because the fork server only imports what it preloads.
"""

from app.services import zygote

zygote.warm()
