"""The Monte Carlo CLI on Dask (scripts/montecarlo.py, auvsim.montecarlo).

A 20-run campaign of the fused scenario on a 2-worker LocalCluster checks
every output and that the metrics are sane; a second campaign runs on an
existing cluster (``--scheduler``, the package and FMUs sent over) with a
parameter grid and the step scenario. The pure parts (grid files, jobs,
intervals) are tested without Dask.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from auvsim.cli import montecarlo as cli
from auvsim import montecarlo as mc


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_fused_campaign_on_a_two_worker_local_cluster(tmp_path: Path, fmu_pair: tuple[Path, Path]) -> None:
    plant, controller = fmu_pair
    out = tmp_path / "mc"
    code = cli.main(
        [
            "--seeds",
            "5",
            "--workers",
            "2",
            "--backend",
            "dask",
            "--out",
            str(out),
            "--no-progress",
            "--plant-fmu",
            str(plant),
            "--controller-fmu",
            str(controller),
        ]
    )
    assert code == 0
    for name in ("runs.csv", "summary.md", "summary.json", "boxplots.png"):
        assert (out / name).is_file(), name
    assert (out / "boxplots.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    rows = read_rows(out / "runs.csv")
    assert len(rows) == 20
    assert sorted(int(r["index"]) for r in rows) == list(range(20))
    assert all(r["error"] == "" for r in rows)
    assert {r["strategy"] for r in rows} == set(mc.STRATEGIES)
    assert {r["sea_state"] for r in rows} == {"1-3-4"}
    by_strategy: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        by_strategy.setdefault(r["strategy"], []).append(r)
        peak, mean_abs, rms = (float(r[k]) for k in ("sse_peak_deg", "sse_mean_abs_deg", "sse_rms_deg"))
        assert 0.0 < mean_abs <= rms <= peak < 10.0, r
        assert 0.0 < float(r["rmse_deg"]) < 5.0
        assert max(float(r[f"sse_peak_ss{c}_deg"]) for c in (1, 3, 4)) == pytest.approx(peak)
        assert r["response_time_s"] == "nan"  # no step in the fused scenario
    for name in ("PID", "ADRC", "FOADRC"):
        assert all(float(r["switches"]) == 0 for r in by_strategy[name])
    # Fusion switches PID -> ADRC -> FOADRC with the schedule, no chattering.
    assert all(1 <= float(r["switches"]) <= 4 for r in by_strategy["fusion"])
    mean = {s: np.mean([float(r["sse_peak_deg"]) for r in v]) for s, v in by_strategy.items()}
    assert mean["FOADRC"] < mean["ADRC"] < mean["PID"]
    assert mean["fusion"] < mean["PID"]

    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 20 and summary["failed"] == 0 and summary["workers"] == 2
    assert summary["backend"] == "dask"
    assert summary["loads"] == 2, "each worker loads the FMUs once and reuses them (fmi2Reset)"
    assert summary["runs_per_s"] > 0
    text = (out / "summary.md").read_text()
    assert "| scenario | sea state | strategy | n | sse_peak_deg" in text
    assert "| fused | 1-3-4 | fusion | 5 |" in text


def test_existing_cluster_with_a_grid_and_the_step_scenario(tmp_path: Path, fmu_pair: tuple[Path, Path]) -> None:
    from distributed import LocalCluster

    plant, controller = fmu_pair
    grid = tmp_path / "grid.toml"
    grid.write_text("[controller]\nfoadrc_memory = [100, 1000]\n")
    out = tmp_path / "mc"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        code = cli.main(
            [
                "--scheduler",
                cluster.scheduler_address,
                "--scenario",
                "step",
                "--sea-states",
                "0",
                "4",
                "--strategies",
                "FOADRC",
                "--seeds",
                "2",
                "--grid",
                str(grid),
                "--out",
                str(out),
                "--no-progress",
                "--no-plots",
                "--plant-fmu",
                str(plant),
                "--controller-fmu",
                str(controller),
            ]
        )
    assert code == 0
    rows = read_rows(out / "runs.csv")
    assert len(rows) == 8
    assert all(r["error"] == "" for r in rows)
    assert {r["controller.foadrc_memory"] for r in rows} == {"100", "1000"}
    for r in rows:
        # FOADRC's TD (r = 0.6 deg/s^2) gives about 6 s.
        assert 5.0 < float(r["response_time_s"]) < 8.0, r
        if r["sea_state"] == "0":
            assert float(r["sse_peak_deg"]) < 0.01, r  # no disturbance: no steady error
        else:
            assert 0.05 < float(r["sse_peak_deg"]) < 5.0, r
    assert "| step | 0 | FOADRC | 100 | 2 |" in (out / "summary.md").read_text()


def test_grid_files_jobs_and_experiments(tmp_path: Path) -> None:
    (tmp_path / "g.json").write_text(json.dumps({"controller.pid_kp": [0.5, 0.6], "plant.wave_gain": 4.0}))
    (tmp_path / "g.toml").write_text('"controller.pid_kp" = [0.5, 0.6]\n[plant]\nwave_gain = 4.0\n')
    for name in ("g.json", "g.toml"):
        assert mc.load_grid(tmp_path / name) == {"controller.pid_kp": [0.5, 0.6], "plant.wave_gain": [4.0]}
    (tmp_path / "bad.json").write_text(json.dumps({"pid_kp": [1]}))
    with pytest.raises(ValueError, match="controller."):
        mc.load_grid(tmp_path / "bad.json")

    grid = mc.load_grid(tmp_path / "g.json")
    jobs = mc.build_jobs("hold", ["PID", "fusion"], [1, 2, 3], sea_states=[3, 5], grid=grid)
    assert len(jobs) == 2 * 2 * 2 * 3
    assert [j.index for j in jobs] == list(range(len(jobs)))
    assert len({(j.sea_state, j.strategy, j.seed, j.grid) for j in jobs}) == len(jobs)
    exp = jobs[-1].experiment()
    assert exp.controller_parameters == {"strategy": 0, "pid_kp": 0.6}
    assert exp.plant_parameters["wave_gain"] == 4.0 and exp.plant_parameters["seed"] == 3
    assert exp.sea_state == ((0.0, 5),) and exp.stop_time == mc.HOLD_DURATION
    fused = mc.build_jobs("fused", ["ADRC"], [7])
    assert [j.sea_state for j in fused] == [mc.FUSED_SEA_STATE]
    assert fused[0].experiment().sea_state == ((0.0, 1), (12.0, 3), (24.0, 4))
    step0 = mc.build_jobs("step", ["PID"], [1], sea_states=[0])[0].experiment()
    assert step0.plant_parameters_if_declared["wave_model"] == 0  # the no-disturbance case
    with pytest.raises(ValueError):
        mc.build_jobs("fused", ["LQR"], [1])


def test_grid_names_are_checked_against_the_fmus(fmu_pair: tuple[Path, Path]) -> None:
    plant, controller = fmu_pair
    mc.check_grid({"controller.foadrc_memory": [100], "plant.wave_gain": [4.0]}, plant, controller)
    with pytest.raises(ValueError, match="no parameter or input 'pid_gain'"):
        mc.check_grid({"controller.pid_gain": [1.0]}, plant, controller)


def test_intervals_and_seed_parsing() -> None:
    rng = np.random.default_rng(1)
    values = rng.normal(2.0, 0.5, 400)
    s = mc.Interval.of([*values, math.nan, math.inf])
    assert s.n == 400 and s.low < 2.0 < s.high
    assert s.high - s.low == pytest.approx(2 * 1.966 * values.std(ddof=1) / 20, rel=0.01)
    assert s.p025 == pytest.approx(2.0 - 1.96 * 0.5, abs=0.15)
    assert mc.Interval.of([]).n == 0
    assert mc.t975(1) == 12.706 and abs(mc.t975(1000) - 1.962) < 0.002
    assert cli.parse_seeds("3") == [1, 2, 3]
    assert cli.parse_seeds("5-7") == [5, 6, 7]
    assert cli.parse_seeds("4,9") == [4, 9]


def test_process_pool_back_end_and_contained_failures(tmp_path: Path, fmu_pair: tuple[Path, Path]) -> None:
    """``--backend pool``: the same campaign without Dask; a grid value the
    controller refuses makes failed rows (with the FMU's reason), not a crash."""
    plant, controller = fmu_pair
    grid = tmp_path / "grid.json"
    grid.write_text(json.dumps({"controller.foadrc_memory": [1000, -3]}))
    out = tmp_path / "mc"
    code = cli.main(
        [
            "--backend",
            "pool",
            "--workers",
            "2",
            "--scenario",
            "hold",
            "--sea-states",
            "2",
            "--strategies",
            "FOADRC",
            "--seeds",
            "2",
            "--grid",
            str(grid),
            "--out",
            str(out),
            "--no-progress",
            "--no-plots",
            "--plant-fmu",
            str(plant),
            "--controller-fmu",
            str(controller),
        ]
    )
    assert code == 1, "failed runs make the command fail"
    rows = read_rows(out / "runs.csv")
    assert [int(r["index"]) for r in rows] == [0, 1, 2, 3]
    good = [r for r in rows if r["controller.foadrc_memory"] == "1000"]
    bad = [r for r in rows if r["controller.foadrc_memory"] == "-3"]
    assert len(good) == len(bad) == 2
    assert all(r["error"] == "" and 0.0 < float(r["sse_peak_deg"]) < 5.0 for r in good)
    assert all("foadrc_memory" in r["error"] and r["sse_peak_deg"] == "" for r in bad), bad
    summary = json.loads((out / "summary.json").read_text())
    assert summary["backend"] == "pool" and summary["failed"] == 2 and summary["runs"] == 4
    assert "## 2 failed runs" in (out / "summary.md").read_text()
