"""The compiled loop's cache is dropped when a module compiled into it changes.

numba keys its on-disk cache on the decorated function's own file; the stepping loop also
inlines ``magic_formula.lateral_packed``, so ``models._compiled.drop_stale_cache`` keeps a
digest of that file beside the cache. Checked on a scratch folder (no recompilation).
"""

from __future__ import annotations

from damperopt.models._compiled import drop_stale_cache


def test_cache_is_dropped_exactly_when_a_dependency_changes(tmp_path):
    module = tmp_path / "_compiled.py"
    dep = tmp_path / "magic_formula.py"
    module.write_text("# loop\n")
    dep.write_text("def f(): return 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    files = [cache / "_compiled._block-10.py311.nbi", cache / "_compiled._block-10.py311.1.nbc"]
    other = cache / "core.run-5.py311.nbi"  # another module's cache is not touched
    for f in files + [other]:
        f.write_text("x")
    assert drop_stale_cache(module, (dep,)) is True  # no digest yet: unknown provenance, dropped
    assert not any(f.exists() for f in files) and other.exists()
    for f in files:
        f.write_text("x")
    assert drop_stale_cache(module, (dep,)) is False  # unchanged dependency: the cache stays
    assert all(f.exists() for f in files)
    dep.write_text("def f(): return 2\n")
    assert drop_stale_cache(module, (dep,)) is True  # edited dependency: dropped
    assert not any(f.exists() for f in files) and other.exists()
