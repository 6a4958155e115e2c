"""The packages' top-level names are what their index says they are."""

from __future__ import annotations

import ltl_envs
import ltl_envs.errors


def test_top_level_exports_the_whole_error_family():
    names = ltl_envs.errors.__all__
    assert "AutomatonFormatError" in names
    for name in names:
        assert name in ltl_envs.__all__
        assert getattr(ltl_envs, name) is getattr(ltl_envs.errors, name)
        assert issubclass(getattr(ltl_envs, name), ltl_envs.LtlEnvsError)
