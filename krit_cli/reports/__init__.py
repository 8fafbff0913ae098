"""Reports: one module per study kind, registered with :func:`register_report`.

``write(result, out_dir, meta) -> list[str]`` writes the files of one study into
``out_dir`` (a staging directory, see :mod:`krit_cli.reports.atomic`) and returns
their names. Modules of this package are discovered automatically.
"""

from __future__ import annotations

from typing import Callable

from ..kinds import KindRegistry

_REPORTS = KindRegistry(__name__, "report for kind '{kind}' registered twice",
                        "no report for study kind '{kind}' (known: {known})", skip={"atomic", "plotting", "tables"})
register_report = _REPORTS.register


def get_report(kind: str) -> Callable:
    return _REPORTS.get(kind)
