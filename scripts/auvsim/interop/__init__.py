"""Interoperability with other importers: the SSP/OSP system files and their
runs in FMPy's SSP master and libcosim (:mod:`.system_files`, :mod:`.importers`), and
the FMI cross-check artifacts (:mod:`.cross_check`). The data they read and
write lives under ``interop/`` in the repository (:data:`INTEROP_DIR`)."""

from ..paths import repo_root

#: The repository's ``interop/`` folder: system files, scenario, connection
#: maps and the cross-check artifacts.
INTEROP_DIR = repo_root() / "interop"
