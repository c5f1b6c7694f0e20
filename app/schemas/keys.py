"""API keys and the audit log."""

from __future__ import annotations

from datetime import datetime
from typing import Any, Literal

from pydantic import Field

from app.core.auth import Role
from app.schemas.base import RequestModel, ResponseModel, StoredResource


class KeyCreate(RequestModel):
    role: Role = Field(description="viewer: read; engineer: designs, simulations, batches, own cords; admin: "
                                   "catalogue approval, deletes, keys")
    name: str = Field(min_length=1, max_length=100, description="A label saying whose key it is")


class KeyEntry(StoredResource):
    kind: Literal["api_key"] = "api_key"
    name: str
    role: Role
    created_by: str = Field(description="Key id of the admin who made it, or anonymous")
    revoked_at: datetime | None


class NewKey(KeyEntry):
    key: str = Field(description="The key to send as Authorization: Bearer <key>. Shown only in this answer: the "
                                 "service keeps a salted digest of it, not the key")


class KeyList(ResponseModel):
    items: list[KeyEntry]
    total: int


class AuditEntry(ResponseModel):
    id: str
    at: datetime
    actor: str = Field(description="Key id of whoever did it, or anonymous")
    action: str = Field(description="delete, approve, create, revoke")
    resource: str = Field(description="design, robust_design, cord, api_key")
    resource_id: str
    detail: dict[str, Any] | None


class AuditPage(ResponseModel):
    items: list[AuditEntry]
    limit: int
    offset: int
