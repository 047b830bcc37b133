"""FMI cross-check artifacts.

``interop/cross_check/<Model>/`` holds, per FMU, ``<Model>_in.csv``,
``<Model>_ref.csv``, ``<Model>_ref.opt`` and a README, made by
``auvsim.interop.cross_check``.  Each FMU is re-simulated
with FMPy from ``_in.csv`` and ``_ref.opt`` alone and compared with
``_ref.csv`` by the cross-check rule (at most 10 % of the samples outside a
band of +-10 % of the reference signal's range).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

from auvsim.interop import cross_check as xc
from auvsim.paths import fmu_dir, repo_root

CROSS_CHECK = repo_root() / "interop" / "cross_check"
MODELS = ["AuvHeadingPlant", "AuvHeadingController"]


@pytest.fixture(scope="module")
def fmus(plant_fmu: Path, controller_fmu: Path) -> dict[str, Path]:
    return {"AuvHeadingPlant": plant_fmu, "AuvHeadingController": controller_fmu}


@pytest.mark.parametrize("model", MODELS)
def test_committed_artifacts_follow_the_cross_check_rules(model: str, fmus: dict[str, Path]) -> None:
    folder = CROSS_CHECK / model
    files = [folder / f"{model}_in.csv", folder / f"{model}_ref.csv", folder / f"{model}_ref.opt", folder / "README.md"]
    for path in files:
        assert path.is_file(), f"{path} missing: run {xc.__file__}"
        assert path.stat().st_size < 100_000, f"{path} is {path.stat().st_size} bytes"
    opts = xc.read_ref_opt(files[2])
    assert opts["StartTime"] < opts["StopTime"] and 0.0 < opts["StepSize"] <= opts["StopTime"] - opts["StartTime"]
    md = read_model_description(str(fmus[model]))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    header = files[0].read_text().splitlines()[0]
    assert header == ",".join(f'"{n}"' for n in ["time", *inputs]), "every input, quoted, time first"
    reference = xc.read_csv(files[1])
    assert reference.dtype.names[0] == "time"
    assert set(reference.dtype.names[1:]) <= set(outputs) and len(reference.dtype.names) - 1 <= 10
    t = reference["time"]
    assert t[0] == pytest.approx(opts["StartTime"]) and t[-1] == pytest.approx(opts["StopTime"])
    assert np.all(np.diff(t) > 0)
    if model == "AuvHeadingPlant":  # the README promises that no heading output wraps
        for name in ("heading", "heading_measured"):
            assert np.ptp(reference[name]) < np.pi, name


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_reproduces_the_reference_within_the_cross_check_band(model: str, fmus: dict[str, Path]) -> None:
    checks = xc.check_model(fmus[model], CROSS_CHECK / model, model)
    report = "\n".join(
        f"  {c.name}: {100 * c.outside_fraction:.1f} % outside, max |dev| {c.max_deviation:.3g} of range {c.signal_range:.3g}"
        for c in checks
    )
    print(f"{model}\n{report}")
    failed = [c.name for c in checks if not c.passed]
    assert not failed, f"{model}: outside the cross-check band: {failed}\n{report}\n(regenerate with {xc.__file__})"


def test_the_generator_writes_a_valid_cross_check_tree(fmus: dict[str, Path]) -> None:
    """Regenerate into build/ in the cross-check repository layout (with the .fmu) and
    let FMPy's own cross-check validator judge it. The regenerated inputs equal the
    committed ones to 1e-12 relative, not character for character: they come from
    numpy's exp, whose SIMD code rounds differently on AVX-512 and AVX2 CPUs (the
    FMUs themselves are checked bit for bit on the committed inputs)."""
    (repo_root() / "build").mkdir(exist_ok=True)
    out = Path(tempfile.mkdtemp(prefix="cross_check-", dir=repo_root() / "build"))  # kept if the test fails
    assert xc.main(["--fmu-dir", str(fmu_dir()), "--out", str(out), "--layout"]) == 0
    for model in MODELS:
        dirs = list(out.glob(f"fmus/2.0/cs/linux64/*/*/{model}"))
        assert len(dirs) == 1, dirs
        model_dir = dirs[0]
        assert validate_test_fmu(str(model_dir)) == []
        assert (model_dir / f"{model}.fmu").is_file()
        committed = CROSS_CHECK / model
        regenerated, original = xc.read_csv(model_dir / f"{model}_in.csv"), xc.read_csv(committed / f"{model}_in.csv")
        assert regenerated.dtype.names == original.dtype.names
        for name in original.dtype.names:
            np.testing.assert_allclose(regenerated[name], original[name], rtol=1e-12, atol=1e-15, err_msg=name)
        assert (model_dir / f"{model}_ref.opt").read_text() == (committed / f"{model}_ref.opt").read_text()
        checks = xc.validate_result(
            xc.read_csv(model_dir / f"{model}_ref.csv"), xc.read_csv(committed / f"{model}_ref.csv")
        )
        assert all(c.passed for c in checks), checks
    shutil.rmtree(out, ignore_errors=True)


def test_the_comparison_rule_rejects_a_wrong_result() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    ref = np.zeros(t.size, dtype=[("time", float), ("y", float)])
    ref["time"], ref["y"] = t, np.sin(t)
    res = ref.copy()
    assert xc.validate_result(res, ref)[0].outside_fraction == 0.0
    res["y"] = np.sin(t) + 0.15  # 7.5 % of the range of 2: inside the 10 % band
    assert xc.validate_result(res, ref)[0].passed
    res["y"] = np.sin(t) + 0.5  # 25 % of the range: everywhere outside
    check = xc.validate_result(res, ref)[0]
    assert not check.passed and check.outside_fraction > 0.9
    res["y"] = np.sin(t)
    res["y"][300:450] += 1.0  # 15 % of the samples far off
    assert not xc.validate_result(res, ref)[0].passed
