"""Alembic migrations of the job store, shipped with the package and applied at start.

:func:`upgrade` brings a database to the newest revision inside the caller's
transaction (the store holds ``BEGIN IMMEDIATE`` on SQLite, an advisory lock on
PostgreSQL, so concurrent first starts of several workers migrate once). A store
created before migrations existed (``metadata.create_all``, no ``alembic_version``
table) has exactly the baseline schema: it is stamped at :data:`BASELINE` and then
upgraded.

A new revision (from a source tree, against a database at the current head)::

    python -c "from damperopt.api.service import migrations as m; m.revision('add a column', 'sqlite:///db')"

then edit the generated file under ``versions/`` (both SQLite and PostgreSQL must
upgrade; ``tests/api/test_service_migrations.py`` checks the result equals
:data:`damperopt.api.service.store.metadata`).
"""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy.engine import Connection

__all__ = ["BASELINE", "LEGACY_TABLES", "config", "upgrade", "current_revision", "head_revision", "revision"]

#: The first revision: the schema ``create_all`` made before migrations.
BASELINE = "0001"
#: Tables of a pre-migration store.
LEGACY_TABLES = frozenset({"jobs", "job_transitions", "workers"})

HERE = Path(__file__).resolve().parent


def config(connection: Connection | None = None, url: str | None = None) -> Config:
    """A programmatic Alembic configuration (no ``alembic.ini``) on ``connection`` or ``url``."""
    cfg = Config()
    cfg.set_main_option("script_location", str(HERE))
    if url is not None:
        cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    cfg.attributes["connection"] = connection
    return cfg


def current_revision(connection: Connection) -> str | None:
    """The revision the database is at (``None``: unversioned)."""
    return MigrationContext.configure(connection).get_current_revision()


def head_revision() -> str:
    head = ScriptDirectory.from_config(config()).get_current_head()
    assert head is not None
    return head


def upgrade(connection: Connection, revision: str = "head") -> None:
    """Migrate the database of ``connection`` (in its open transaction) to ``revision``."""
    cfg = config(connection)
    tables = set(sa.inspect(connection).get_table_names())
    if "alembic_version" not in tables and LEGACY_TABLES <= tables:
        command.stamp(cfg, BASELINE)  # made by create_all before migrations: the baseline schema
    command.upgrade(cfg, revision)


def revision(message: str, url: str) -> None:  # pragma: no cover - a developer's tool
    """Generate a new revision file by comparing the database at ``url`` with the store's metadata."""
    command.revision(config(url=url), message=message, autogenerate=True)
