"""The lessons this server offers: :class:`lessons.catalog.Registry` (the catalog, minus
lessons that fail to import, plus ``--lesson-module`` extras) under the app's name.

The catalog is the one registry; this module only re-exports it for the app's imports.
"""

from __future__ import annotations

from jacobian_tutor.lessons.catalog import Entry, Registry

__all__ = ["Entry", "Registry"]
