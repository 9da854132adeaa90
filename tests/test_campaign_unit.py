"""Campaign pieces that need no LIGGGHTS."""

from __future__ import annotations

import io
import json

import pytest
from tests_support import StopAfter, completed


def test_campaign_progress_says_what_it_does_before_the_first_run(tmp_path):
    from calib.progress import CampaignProgress

    buf = io.StringIO()
    p = CampaignProgress(budget=12, stream=buf)
    p.start("kure2021", 2, 5, tmp_path, bed=True)
    p.update(6, None, None, 5)
    first, second = buf.getvalue().splitlines()
    assert "at most 12 runs, 2 at a time, 5 already in the store" in first and "settled bed" in first
    # a campaign with a validation says the runs that follow its budget
    buf2 = io.StringIO()
    CampaignProgress(budget=16, stream=buf2).start("ucgul2020", 1, 16, tmp_path, validation=11)
    assert "at most 16 runs, then 11 validation runs at the chosen point, 1 at a time" in buf2.getvalue()
    assert second.startswith("runs 6/12 (5 reused)") and "timing after the first run" in second
    assert "nan" not in second


def test_campaign_progress_shows_the_best_in_the_targets_units():
    from calib.doe import Target
    from calib.progress import CampaignProgress
    from calib.store import RunRecord

    buf = io.StringIO()
    p = CampaignProgress(budget=12, stream=buf)
    t = Target("draught_N@wing0", "draught_N", "wing0", 57.3, 2.9, 3)
    rec = RunRecord("k", 0, "design", "wing0", 1, {"E": 2e6}, "completed", {"draught_N": 63.1}, "", 10.0, "r")
    p.update(1, rec, {t.name: 61.24}, 0, [t])
    line = buf.getvalue()
    assert "best draught_N 61.24 (target 57.3 ± 2.9)" in line and "min left" in line
    # the run just finished: where it was and what it gave
    assert "last: wing0 seed 1 (design) at E 2e+06 completed: draught_N 63.1" in line


def test_best_observed_ignores_validation_runs(tmp_path):
    # a finished, undeclared campaign rerun must choose the same point: the validation
    # runs made at that point (fresh seeds) must not move the choice
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    t = doe.targets[0]
    camp = Campaign(doe, tmp_path, quiet=True)
    runs = [
        ("design", {"mu_r": 0.1}, t.mean + 1.0 * t.sd),
        ("design", {"mu_r": 0.2}, t.mean + 1.5 * t.sd),
        ("validate", {"mu_r": 0.1}, t.mean + 9.0 * t.sd),  # an unlucky fresh seed
    ]
    for i, (phase, params, v) in enumerate(runs):
        camp.store.claim(
            f"k{i}", trial=i, phase=phase, condition=t.condition, replicate=1, params=params, run_dir="r"
        )
        camp.store.finish(f"k{i}", "completed", {t.measure: v}, "", 1.0, 1.0)
    from calib.campaign.replay import best_observed

    assert best_observed(camp.store.records(), doe.targets) == {"mu_r": 0.1}


class _PileModel:
    """An executor that answers every run at once with a noisy linear pile: the angle
    (deg) grows with sand-sand rolling resistance. Stands in for LIGGGHTS in a test of the
    campaign's loop (design, search, verification seeds, budget), nothing else."""

    def __init__(self):
        self.seeds: list[tuple[float, int]] = []

    def submit(self, fn, store_path, key, job):
        from concurrent.futures import Future

        import numpy as np_

        mu_r, seed = job.case_data["sand_sand"]["rolling_friction"], job.case_data["particles"]["seed"]
        self.seeds.append((mu_r, seed))
        f = Future()
        angle = 18.0 + 25.0 * mu_r + np_.random.default_rng(seed).normal(0, 0.3)
        f.set_result(
            {
                "status": "completed",
                "measures": {"angle_deg": angle},
                "message": "",
                "wall_s": 0.0,
                "loop_s": 0.0,
            }
        )
        return f

    def as_completed(self, futures):
        return iter(list(futures))

    def shutdown(self):
        pass


def test_the_loop_designs_searches_verifies_on_fresh_seeds_and_keeps_the_budget(tmp_path, monkeypatch):
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    from calib.store import Store

    db = tmp_path / "campaign.sqlite"
    seen = []

    class _Watching(_PileModel):  # what the store says while the search runs
        def submit(self, fn, *args, **kwargs):
            seen.append(Store(db, readonly=True).get_meta("out_of_reach"))
            return super().submit(fn, *args, **kwargs)

    # an earlier search's verdict (its bounds since widened) does not stand for this one
    Store(db).set_meta("out_of_reach", {"target": "angle_deg"})
    ex = _Watching()
    res = Campaign(doe, tmp_path, quiet=True, executor=ex).run()
    assert seen and not any(seen)
    assert res.started <= doe.budget == 16
    assert res.declared is not None, res.out_of_reach
    # 18 + 25 mu_r = 26 deg at mu_r = 0.32
    assert abs(res.declared.point["mu_r"] - 0.32) < 0.05
    verify = [s for m, s in ex.seeds if s >= 501]
    assert verify and all(s < 1001 for s in verify)
    # a rerun finds every run in the store and starts none
    again = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    assert again.started == 0 and again.declared is not None


def test_a_campaign_reads_as_running_until_its_validation_has_run(tmp_path, monkeypatch):
    # `calib status` said "finished" while the Table 4 validation runs went on for hours
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import CampaignState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, quiet=True, executor=_PileModel())
    states = []
    monkeypatch.setattr(camp.doe, "validation_conditions", {"again": {}}, raising=False)
    monkeypatch.setattr(camp, "validate", lambda point: states.append(camp.store.state()) or [])
    camp.run()
    assert states == [CampaignState.RUNNING]
    assert camp.store.state() is CampaignState.FINISHED


def test_running_jobs_show_their_own_progress(tmp_path):
    from calib.executors import ProgressFile
    from calib.progress import CampaignProgress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    s = Tty()
    prog = CampaignProgress(8, stream=s)
    prog.start("kure2021", 2, 0, tmp_path)
    ProgressFile(tmp_path / "a")("tool pass", 450, 1000)
    prog.tick({"k1": ("wing0 s1", tmp_path / "a"), "k2": ("wing1 s1", tmp_path / "b")})
    out = s.getvalue()
    # rich bars: the campaign's, then one per running job with its stage and share
    assert "runs" in out and "0/8" in out
    assert "wing0 s1" in out and "tool pass 45 %" in out and "450/1000" in out
    # wing1's job has no progress file yet: queued behind the pool, so no bar of its own
    assert "wing1 s1" not in out and list(prog._job_tasks) == ["k1"]
    ProgressFile(tmp_path / "b")("settle", 10, 100)
    prog.tick({"k2": ("wing1 s1", tmp_path / "b")})  # wing0's job finished: its bar goes
    assert list(prog._job_tasks) == ["k2"] and "wing1 s1" in s.getvalue()
    prog.close()


def test_a_log_hears_from_long_runs(tmp_path):
    from calib.executors import ProgressFile
    from calib.progress import CampaignProgress

    s = io.StringIO()  # a log file: no bars, a line on the running jobs now and then
    prog = CampaignProgress(8, stream=s)
    ProgressFile(tmp_path / "a")("tool pass", 450, 1000)
    running = {"k1": ("Org s1", tmp_path / "a"), "k2": ("D1 s1", tmp_path / "b")}
    prog.tick(running)
    assert s.getvalue() == ""  # not yet: heartbeat_s has not passed
    prog.heartbeat_s = 0.0
    prog.tick(running)
    line = s.getvalue()
    assert (
        line.startswith("  running (")
        and "Org s1 tool pass 45 %" in line
        and "1 queued or starting" in line
        and "D1" not in line
    )
    # a second sighting of the same stage gives its rate, hence the time left in it
    (tmp_path / "c").mkdir()
    later = {"k3": ("N2 s1", tmp_path / "c")}
    for step, t in ((450, 1000.0), (550, 1060.0)):
        (tmp_path / "c" / "progress.json").write_text(
            json.dumps({"stage": "tool pass", "step": step, "total": 1000, "t": t})
        )
        prog.tick(later)
    assert s.getvalue().splitlines()[-1].endswith("N2 s1 tool pass 55 %, about 4 min left")


def test_report_draws_the_pile_the_traces_and_the_furrow(tmp_path):
    import numpy as np
    import pandas as pd

    from calib.doe import load_doe
    from calib.report import write_report
    from calib.resources import cases_dir
    from calib.store import Store

    r = np.linspace(0.0, 0.1, 30)
    pile = {
        "angle_deg": 26.0,
        "pile_profile_r_m": list(r),
        "pile_profile_h_m": list(np.clip(0.05 - 0.5 * r, 0, None)),
        "pile_flank_m": [0.05, -0.5],
    }
    run = tmp_path / "run1"
    run.mkdir()
    pd.DataFrame({"x_m": np.linspace(0, 0.2, 20), "Fx_N": np.linspace(0, 20, 20)}).to_csv(
        run / "force.csv", index=False
    )
    tool = {
        "draught_N": 20.0,
        "window_m": [0.08, 0.19],
        "furrow_y_m": [-0.05, 0.0, 0.05],
        "furrow_z_m": [0.2, 0.15, 0.2],
        "furrow_z_before_m": [0.2, 0.2, 0.2],
        "furrow_area_mm2": 2500.0,
    }
    for name, doe_file, cond, measures in (
        ("pile", cases_dir() / "smoke" / "doe_aor.yaml", "fast_lift", pile),
        ("tool", cases_dir() / "diagnosis" / "doe.yaml", "d05", tool),
    ):
        out = tmp_path / name
        s = Store(out / "campaign.sqlite")
        s.claim("k", trial=0, phase="design", condition=cond, replicate=1, params={}, run_dir=str(run))
        s.finish("k", "completed", measures, "", 1.0, 1.0)
        s.set_meta("best_point", {})
        write_report(load_doe(doe_file), out)
    assert (tmp_path / "pile" / "plots" / "pile_profiles.png").is_file()
    assert (tmp_path / "tool" / "plots" / "force_traces.png").is_file()
    assert (tmp_path / "tool" / "plots" / "furrows.png").is_file()


def test_a_case_warning_is_said_once(tmp_path):
    from calib.progress import CampaignProgress
    from calib.store import RunRecord

    s = io.StringIO()
    prog = CampaignProgress(4, stream=s)
    for seed, mm in ((1, 19), (2, 15)):  # the same warning, its figure a little different
        rec = RunRecord(
            f"k{seed}", 0, "design", "Org", seed, {}, "completed",
            {"draught_N": 60.0, "confinement_warning": f"the surface rose {mm} mm at a side wall"},
            "", 10.0, "runs/x",
        )  # fmt: skip
        prog.update(seed, rec, None, 0)
    out = s.getvalue()
    assert out.count("the surface rose") == 1 and "warning (Org seed 1): the surface rose 19 mm" in out


def test_a_progress_file_carries_its_stages_start_so_one_read_gives_the_time_left(tmp_path):
    from calib.executors import ProgressFile, read_progress, stage_left_s

    pf = ProgressFile(tmp_path)
    pf("bed", 10, 100)
    first = read_progress(tmp_path)
    pf.last = 0.0  # past every_s
    pf("bed", 60, 100)
    p = read_progress(tmp_path)
    assert (p["stage_t"], p["stage_step"]) == (first["t"], 10)
    p.update(t=p["stage_t"] + 100.0)  # 50 steps in 100 s: 40 left take 80 s
    assert stage_left_s(p) == pytest.approx(80.0)
    pf.last = 0.0
    pf("pass", 5, 1000)  # a new stage starts its own clock
    p = read_progress(tmp_path)
    assert p["stage_step"] == 5 and p["stage_t"] > first["t"] and stage_left_s(p) is None


def test_a_stop_request_lets_the_running_runs_finish_and_the_rest_resume(tmp_path, monkeypatch):
    import calib.campaign.checks as campaign_mod
    import calib.executors as executors_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir
    from calib.status import campaign_status, format_status

    model = _PileModel()

    def pile(*args):  # execute_run's arguments
        from calib.executors import RunJob

        return model.submit(None, None, None, RunJob(*args[:6], overrides=args[6])).result()

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(executors_mod, "execute_run", pile)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, quiet=True, executor=StopAfter(tmp_path, 2))
    with pytest.raises(CampaignStopped, match="stopped on request") as e:
        camp.run()
    design = doe.design["runs"]
    assert e.value.not_started == design - 2 and camp.started == 2
    counts = {}
    for r in camp.store.records(finished_only=False):
        counts[r.status] = counts.get(r.status, 0) + 1
    assert counts == {"completed": 2, "pending": design - 2}  # the queued rows stay claimable
    assert not (tmp_path / "STOP").exists()  # the request was for that invocation
    text = format_status(campaign_status(tmp_path))
    assert "stopped on request" in text and "to go on: calib run" in text
    # resumed: the two finished runs are reused, the others run
    res = Campaign(doe, tmp_path, quiet=True, executor=StopAfter(tmp_path, 10**6)).run()
    assert res.started >= design - 2 and len(model.seeds) == 2 + res.started


class _AlwaysFails(_PileModel):
    """Every run fails alike (``message``), or differently where ``message`` is None."""

    def __init__(self, message: str | None):
        super().__init__()
        self.message = message

    def submit(self, fn, store_path, key, job):
        from concurrent.futures import Future

        self.seeds.append((0.0, job.case_data["particles"]["seed"]))
        f = Future()
        text = self.message or f"ERROR: atom {len(self.seeds)} out of range"
        f.set_result(
            {
                "status": "failed",
                "failure": "liggghts_error",
                "measures": {},
                "message": text,
                "wall_s": 1.0,
                "loop_s": 1.0,
            }
        )
        return f


def test_a_search_run_without_a_result_stops_the_campaign_and_runs_again(tmp_path, monkeypatch):
    """An errored design run (a LIGGGHTS killed from outside) is no answer of the model:
    the campaign does not conclude on it as a failed point; the next call runs it again
    and the search goes on to its conclusion. Errored runs alike stop it as failed ones do."""
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.campaign.batch import SAME_FAILURE_STOP
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir
    from calib.status import campaign_status, format_status
    from calib.store import CampaignState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")

    class _FirstErrors(_PileModel):
        def __init__(self, how_many):
            super().__init__()
            self.left = how_many

        def submit(self, fn, store_path, key, job):
            f = super().submit(fn, store_path, key, job)
            if self.left:
                self.left -= 1
                f = type(f)()
                f.set_result(
                    {
                        "status": "errored",
                        "measures": {},
                        "message": "killed\nby signal 9",
                        "wall_s": 0.0,
                        "loop_s": 0.0,
                    }
                )
            return f

    with pytest.raises(
        CampaignStopped, match=r"1 run\(s\) of its search ended without a result .* errored: killed"
    ) as e:
        Campaign(doe, tmp_path / "one", quiet=True, executor=_FirstErrors(1)).run()
    assert e.value.unrun and not e.value.failing
    first = Campaign(doe, tmp_path / "one", quiet=True, executor=_PileModel())
    assert "runs left without a result" in format_status(campaign_status(tmp_path / "one"))
    first.run()
    assert first.store.state() is CampaignState.FINISHED and first.store.get_meta("concluded")
    assert first.store.table()["status"].eq("completed").all()
    # every run of the budget erroring alike (a full disk) stops after SAME_FAILURE_STOP
    alike = _FirstErrors(10**6)
    with pytest.raises(CampaignStopped, match="failed the same way .errored: killed") as e:
        Campaign(doe, tmp_path / "alike", quiet=True, executor=alike).run()
    assert e.value.failing and SAME_FAILURE_STOP <= len(alike.seeds) < doe.budget


def test_a_campaign_whose_every_run_fails_alike_stops_and_says_so(tmp_path, monkeypatch):
    """Failed runs are data, but a budget of runs failing the same way is hours lost: the
    campaign stops after SAME_FAILURE_STOP of them, with the failure named; runs that
    fail in different ways go on."""
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.campaign.batch import SAME_FAILURE_STOP
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir
    from calib.status import campaign_status, format_status

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    model = _AlwaysFails("ERROR: Unknown pair style")
    with pytest.raises(
        CampaignStopped, match="failed the same way .liggghts_error: ERROR: Unknown pair style"
    ) as e:
        Campaign(doe, tmp_path / "alike", quiet=True, executor=model).run()
    assert e.value.failing and SAME_FAILURE_STOP <= len(model.seeds) < doe.budget
    assert "every run it started failed the same way" in format_status(campaign_status(tmp_path / "alike"))
    varied = _AlwaysFails(None)
    Campaign(doe, tmp_path / "varied", quiet=True, executor=varied).run()
    assert len(varied.seeds) == doe.budget


def test_the_campaign_tells_the_surrogate_what_a_run_costs(tmp_path):
    """ucgul2020's low restitution stiffens the unloading spring and shortens the time step:
    the cost the surrogate weighs (doe optimiser.settings.cost_loss_slack) says so."""
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    c = Campaign(load_doe(cases_dir() / "ucgul2020" / "doe.yaml"), tmp_path)
    opt = c._optimiser()
    assert opt.cost is not None and opt.settings.cost_loss_slack > 0
    assert opt.cost({"e": 0.1, "Y": 8e6}) > 2.5 * opt.cost({"e": 0.7, "Y": 8e6})


def test_a_resumed_search_reuses_its_runs_when_the_optimiser_has_changed(tmp_path, monkeypatch):
    """The replay asks anew; where a trial ran at another point (here: other candidate
    settings), the stored run stands in for the ask instead of being orphaned."""
    from collections import Counter

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe.optimiser["batch"] = 1
    Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    first = {
        (r.trial, r.key) for r in Campaign(doe, tmp_path, quiet=True).store.records() if r.phase == "search"
    }
    assert first
    doe.optimiser["settings"] = {"candidates": 256, "local_candidates": 40}  # other asks
    out = io.StringIO()
    camp = Campaign(doe, tmp_path, executor=_PileModel())
    camp.progress.stream = out
    camp.run()
    search = [r for r in camp.store.records() if r.phase == "search"]
    assert {(r.trial, r.key) for r in search} >= first
    # one search point per trial: no trial ran twice
    assert max(Counter(r.trial for r in search).values()) == 1
    assert "its finished runs are reused" in out.getvalue()


def test_a_resumed_campaign_follows_its_stored_verification_when_the_rules_changed(tmp_path, monkeypatch):
    """A changed trigger would start verifying elsewhere (or later): the replay follows
    the stored path instead, and with the same equivalence test it declares the same
    point without a new simulation."""
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    first = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    assert first.declared is not None
    doe.optimiser["settings"] = {"declare_band_fraction": 0.2, "candidates": 512}
    again = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    assert again.started == 0
    assert again.declared is not None and again.declared.point == first.declared.point


def test_a_resumed_trial_and_error_follows_its_stored_steps_when_they_changed(tmp_path, monkeypatch):
    """Trial and error with another first step would walk elsewhere: the replay runs the
    stored steps instead, and reaches the same declaration without a new simulation."""
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe.design = {**doe.design, "kind": "none"}
    doe.optimiser = {**doe.optimiser, "kind": "trial_and_error", "batch": 1}
    mu_r = next(p for p in doe.parameters if p.name == "mu_r")
    mu_r.start, mu_r.step = 0.1, 0.1
    first = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    assert first.declared is not None and first.started >= 2
    mu_r.step = 0.07  # other steps: other points
    again = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    assert again.started == 0
    assert again.declared is not None and again.declared.point == first.declared.point


def test_a_resumed_replay_supersedes_a_claim_it_ran_elsewhere(tmp_path, monkeypatch):
    """A row an earlier invocation claimed for a search trial and never ran (killed, or
    its optimiser since changed) is marked superseded once the replay runs that trial
    at its stored point, so that it no longer counts as left to run."""
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import RunState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe.optimiser["batch"] = 1
    camp = Campaign(doe, tmp_path, quiet=True, executor=_PileModel())
    camp.run()
    trial = min(r.trial for r in camp.store.records() if r.phase == "search")
    camp.store.claim(
        "stale",
        trial=trial,
        phase="search",
        condition="fast_lift",
        replicate=1,
        params={"mu_r": 0.55},
        run_dir="r",
    )
    # a store that does not record its conclusion (older than calib's "concluded") is
    # replayed on a rerun, as an unfinished one is
    camp.store.set_meta("concluded", None)
    again = Campaign(doe, tmp_path, quiet=True, executor=_PileModel())
    assert again.run().started == 0
    assert again.store.get("stale").status == RunState.SUPERSEDED


def test_supersede_keeps_every_key_of_the_batch_and_stored_trials_count_seeds(tmp_path):
    """A row first claimed for trial 7 and asked again at trial 8 in the same batch is
    kept (a claim keeps its row's first trial); a trial's seeds are counted once over its
    conditions."""
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import RunState

    camp = Campaign(load_doe(cases_dir() / "smoke" / "doe_aor.yaml"), tmp_path, quiet=True)
    st = camp.store
    for key, trial in (("A2", 7), ("B", 7), ("C", 7)):
        st.claim(
            key, trial=trial, phase="search", condition="c1", replicate=1, params={"k": key}, run_dir="r"
        )
    camp.batches.supersede({(7, "search"): {"B"}, (8, "search"): {"A2"}})
    assert st.get("A2").status == RunState.PENDING and st.get("C").status == RunState.SUPERSEDED
    for key, cond in (("v1", "c1"), ("v2", "c2")):
        st.claim(
            key, trial=9, phase="verify", condition=cond, replicate=501, params={"mu_r": 0.3}, run_dir="r"
        )
        st.finish(key, "completed", {"angle_deg": 26.0}, "", 1.0, 1.0)
    from calib.campaign.replay import stored_trials

    assert stored_trials(st.records()) == [("verify", {"mu_r": 0.3}, 1)]


def test_a_finished_campaign_is_not_searched_again_with_the_same_doe(tmp_path, monkeypatch):
    """A rerun of a finished campaign gives its stored answer without replaying the
    optimiser (a changed optimiser would search it anew); a changed doe searches again."""
    import dataclasses

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import RunState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    first = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    (tmp_path / "best.yaml").unlink()
    # a claim an earlier replay left behind is no run left to do
    first_store = Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).store
    first_store.claim(
        "left", trial=99, phase="verify", condition="fast_lift", replicate=509, params={}, run_dir="r"
    )

    class _Refuses(_PileModel):
        def submit(self, *a):
            raise AssertionError("a finished campaign started a run")

    again = Campaign(doe, tmp_path, quiet=True, executor=_Refuses())
    monkeypatch.setattr(again, "_optimiser", lambda: pytest.fail("the optimiser was replayed"))
    res = again.run()
    assert res.started == 0 and res.best_point == first.best_point
    assert (res.declared is None) == (first.declared is None)
    if first.declared is not None:
        assert res.declared.point == first.declared.point
    assert (tmp_path / "best.yaml").is_file()  # written again from the store
    assert again.store.get("left").status == RunState.SUPERSEDED
    more = Campaign(
        dataclasses.replace(doe, budget=doe.budget + 4), tmp_path, quiet=True, executor=_PileModel()
    )
    replayed = []
    own = more._optimiser
    monkeypatch.setattr(more, "_optimiser", lambda: replayed.append(1) or own())
    more.run()  # another question: the optimiser is replayed and searches on
    assert replayed


def test_a_run_queued_again_does_not_show_its_killed_attempts_progress(tmp_path, monkeypatch):
    """A run folder keeps progress.json from an attempt killed with its campaign; queued
    again, the run would show as running at that step until it starts."""
    from pathlib import Path

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.identity import run_key
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    seen = []

    class _Looks(_PileModel):
        def submit(self, fn, store_path, key, job):
            seen.append((Path(job.run_dir) / "progress.json").exists())
            return super().submit(fn, store_path, key, job)

    camp = Campaign(doe, tmp_path, quiet=True, executor=_Looks())
    first = camp._specs({"mu_r": 0.3}, [1], "design", 0)[0]
    stale = tmp_path / "runs" / run_key(doe.case_for(first.condition, first.point, first.replicate))
    stale.mkdir(parents=True)
    (stale / "progress.json").write_text(json.dumps({"stage": "bed", "step": 7, "total": 100, "t": 0}))
    camp.run_specs([first])
    assert seen == [False]


def test_a_conclusion_stands_only_for_its_own_doe_and_until_runs_are_redone(tmp_path, monkeypatch):
    """Another doe's search clears the conclusion as it starts (killed before its own, it
    must not pass for the first doe's answer); so do timeouts to run again; and the dry
    run reads the conclusion as calib run does."""
    import dataclasses

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign, is_concluded
    from calib.doe import load_doe
    from calib.plan import campaign_plan
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, quiet=True, executor=_PileModel())
    camp.run()
    assert is_concluded(camp.store, doe)
    plan = campaign_plan(dataclasses.replace(doe, preflighted=True), tmp_path, jobs=1)
    assert plan.concluded and plan.runs_left == 0 and not plan.next

    other = Campaign(
        dataclasses.replace(doe, budget=doe.budget + 4), tmp_path, quiet=True, executor=_PileModel()
    )
    seen = []
    design = other._design_phase

    def looks(*a):  # the first thing the other search does: the old conclusion is gone by then
        seen.append(other.store.get_meta("concluded"))
        return design(*a)

    monkeypatch.setattr(other, "_design_phase", looks)
    other.run()
    assert seen == [None]

    camp.store.set_meta("concluded", {"doe": "x"})
    key = camp.store.records()[0].key
    camp.store.finish(key, "failed", {}, "timeout", 1.0, 1.0, failure="timeout")
    assert camp.store.retry_timeouts() == 1 and camp.store.get_meta("concluded") is None


def test_a_mirror_gets_the_store_after_every_run_and_a_failing_one_stops_nothing(tmp_path, monkeypatch):
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import Store

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    counts = []

    class _Counts(_PileModel):
        def submit(self, *a):  # what the mirror holds as each run is submitted
            db = tmp_path / "copy" / "campaign.sqlite"
            counts.append(Store(db).finished_count() if db.is_file() else 0)
            return super().submit(*a)

    res = Campaign(doe, tmp_path / "run", quiet=True, executor=_Counts(), mirror=tmp_path / "copy").run()
    copy = Store(tmp_path / "copy" / "campaign.sqlite")
    assert copy.finished_count() == res.total and copy.get_meta("concluded") is not None
    assert counts[-1] > 0  # copied during the campaign, not only at its end
    (tmp_path / "blocked").write_text("a file where the mirror folder should be")
    again = Campaign(doe, tmp_path / "run2", quiet=True, executor=_PileModel(), mirror=tmp_path / "blocked")
    assert again.run().total == res.total


def test_the_mirror_gets_the_answer_before_any_validation_run(tmp_path, monkeypatch):
    # an out-of-reach verdict took a 15 min validation pass to reach the mirror: a machine
    # lost meanwhile would have taken the answer with it
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    c = Campaign(doe, tmp_path / "run", quiet=True, executor=_PileModel(), mirror=tmp_path / "copy")
    copies = []
    own = c.batches.copy_to_mirror
    monkeypatch.setattr(
        c.batches,
        "copy_to_mirror",
        lambda *a: copies.append((c.store.get_meta("answered"), c.store.get_meta("concluded"))) or own(*a),
    )
    c.run()
    assert any(answered is not None and concluded is None for answered, concluded in copies)


def test_a_folder_without_a_store_resumes_from_its_mirror_and_never_overwrites_it(tmp_path, monkeypatch):
    # a new machine: out/ is gone, the mirror under results/ holds the finished runs
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.campaign.copy import copy_campaign
    from calib.doe import load_doe
    from calib.errors import CalibError
    from calib.resources import cases_dir
    from calib.store import Store

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    mirror = tmp_path / "results"
    first = Campaign(doe, tmp_path / "machine1", quiet=True, executor=_PileModel(), mirror=mirror).run()

    class _Refuses(_PileModel):
        def submit(self, *a):
            raise AssertionError("a run already in the mirror started again")

    again = Campaign(doe, tmp_path / "machine2", quiet=True, executor=_Refuses(), mirror=mirror)
    assert again.restored
    res = again.run()
    assert res.started == 0 and res.best_point == first.best_point
    # a timeout retried on the new machine: the mirror's run is copied over, not refused
    mirror_store = Store(mirror / "campaign.sqlite")
    key = mirror_store.records()[0].key
    mirror_store.finish(key, "failed", {}, "timeout", 1.0, 1.0, failure="timeout")
    ex = _PileModel()
    third = Campaign(doe, tmp_path / "machine3", quiet=True, executor=ex, mirror=mirror, retry_timeouts=True)
    assert third.restored and third.run().started == 1 and len(ex.seeds) == 1
    assert Store(mirror / "campaign.sqlite").get(key).status == "completed"
    # a campaign begun afresh elsewhere must not replace the mirror's runs with fewer
    fresh = tmp_path / "fresh"
    Store(fresh / "campaign.sqlite")  # an empty store
    before = (mirror / "campaign.sqlite").read_bytes()
    with pytest.raises(
        CalibError, match=r"holds \d+ finished run\(s\) that .* has no result of: not overwritten"
    ):
        copy_campaign(fresh, mirror)
    assert (mirror / "campaign.sqlite").read_bytes() == before
    # an old folder whose row of a run still reads running, while another machine finished
    # it into the mirror: refused before anything runs, not overwritten at the first copy
    stale = tmp_path / "machine1"
    with Store(stale / "campaign.sqlite")._conn() as c:
        c.execute("UPDATE runs SET status='running' WHERE key=?", (key,))
    with pytest.raises(CalibError, match="move .* aside and run the same command"):
        Campaign(doe, stale, quiet=True, executor=_Refuses(), mirror=mirror).run()
    assert (mirror / "campaign.sqlite").read_bytes() == before


def test_a_validation_run_without_a_result_runs_again_on_the_next_call(tmp_path, monkeypatch):
    # an errored run (LIGGGHTS killed by the OOM killer, a full disk) is no result: the
    # campaign must not conclude around it, or its Table 4 row stays empty for good
    import dataclasses

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.space import VALIDATION_SEED0
    from calib.status import campaign_status, format_status
    from calib.store import CampaignState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe = dataclasses.replace(
        doe, validation_conditions={"slow": {"cylinder.lift_speed_m_s": 0.04}}, validation_replicates=1
    )

    class _OneErrors(_PileModel):
        errored = 0

        def submit(self, fn, store_path, key, job):
            f = super().submit(fn, store_path, key, job)
            if job.case_data["particles"]["seed"] >= VALIDATION_SEED0 and not _OneErrors.errored:
                _OneErrors.errored += 1
                f = type(f)()
                f.set_result(
                    {"status": "errored", "measures": {}, "message": "killed", "wall_s": 0.0, "loop_s": 0.0}
                )
            return f

    first = Campaign(doe, tmp_path, quiet=True, executor=_OneErrors())
    first.run()
    assert _OneErrors.errored == 1 and first.store.get_meta("concluded") is None
    assert first.store.state() is CampaignState.STOPPED
    assert "runs left without a result" in format_status(campaign_status(tmp_path))
    ex = _PileModel()
    again = Campaign(doe, tmp_path, quiet=True, executor=ex)
    monkeypatch.setattr(again, "_optimiser", lambda: pytest.fail("the search was replayed"))
    again.run()
    assert again.started == 1 and ex.seeds[0][1] >= VALIDATION_SEED0  # only the errored one ran
    assert again.store.get_meta("concluded") is not None


def test_one_case_under_two_names_in_a_batch_runs_once(tmp_path, monkeypatch):
    # a validation condition equal to a fitted one: two LIGGGHTS in one folder otherwise
    import dataclasses

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.space import VALIDATION_SEED0

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe = dataclasses.replace(doe, validation_conditions={"same": {}}, validation_replicates=2)
    ex = _PileModel()
    camp = Campaign(doe, tmp_path, quiet=True, executor=ex)
    camp.run()
    validated = [s for _, s in ex.seeds if s >= VALIDATION_SEED0]
    assert sorted(validated) == [VALIDATION_SEED0, VALIDATION_SEED0 + 1]
    assert camp.store.get_meta("concluded") is not None


def test_an_error_mid_batch_leaves_the_queued_runs_unstarted(tmp_path, monkeypatch):
    import time

    import calib.campaign.checks as campaign_mod
    import calib.executors as executors_mod
    from calib.campaign import Campaign, RunSpec
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    ran = []

    def run(case_data, *rest):
        ran.append(case_data["particles"]["seed"])
        time.sleep(0.5)
        return completed(1.0)

    monkeypatch.setattr(executors_mod, "execute_run", run)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, jobs=1, quiet=True)
    own, calls = camp.batches.claim, []

    def claim(*a):
        calls.append(1)
        if len(calls) == 3:
            raise RuntimeError("the store is locked")
        return own(*a)

    monkeypatch.setattr(camp.batches, "claim", claim)
    specs = [RunSpec({"mu_r": 0.2}, "fast_lift", seed, "design", 0) for seed in (1, 2, 3)]
    with pytest.raises(RuntimeError, match="locked"):
        camp.run_specs(specs)
    time.sleep(0.6)
    # a batch is submitted once all of it is claimed (checkpointed passes first): the
    # two claimed runs never started, and their rows stay claimable
    assert ran == []
    assert {r.replicate for r in camp.batches.store.records(finished_only=False)} == {1, 2}


def test_a_campaign_stopped_in_its_validation_resumes_there_without_replaying_its_search(
    tmp_path, monkeypatch
):
    import dataclasses
    from concurrent.futures import Future

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.executors import NOT_STARTED
    from calib.resources import cases_dir
    from calib.space import VALIDATION_SEED0
    from calib.store import CampaignState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    doe = dataclasses.replace(
        doe, validation_conditions={"slow": {"cylinder.lift_speed_m_s": 0.04}}, validation_replicates=2
    )

    class _StopsInValidation(_PileModel):
        def submit(self, fn, store_path, key, job):
            if job.case_data["particles"]["seed"] > VALIDATION_SEED0:  # the second seed: a walltime
                f = Future()
                f.set_result({"status": NOT_STARTED})
                return f
            return super().submit(fn, store_path, key, job)

    first = Campaign(doe, tmp_path, quiet=True, executor=_StopsInValidation())
    with pytest.raises(CampaignStopped):
        first.run()
    assert first.store.state() is CampaignState.STOPPED and first.store.get_meta("concluded") is None
    point = first.store.get_meta("best_point")
    ex = _PileModel()
    again = Campaign(doe, tmp_path, quiet=True, executor=ex)
    monkeypatch.setattr(again, "_optimiser", lambda: pytest.fail("the search was replayed"))
    res = again.run()
    assert [s for _, s in ex.seeds] == [VALIDATION_SEED0 + 1] * 2  # both conditions' second seed
    assert res.best_point == point and again.store.get_meta("concluded") is not None
    assert again.store.state() is CampaignState.FINISHED
    # the progress total counts each validation run once, not its reused rows again
    assert again.progress.budget == again.store.finished_count()
    # another question (a larger budget) searches again: the stored answer was for the old one
    more = Campaign(
        dataclasses.replace(doe, budget=doe.budget + 4), tmp_path, quiet=True, executor=_PileModel()
    )
    replayed = []
    own = more._optimiser
    monkeypatch.setattr(more, "_optimiser", lambda: replayed.append(1) or own())
    more.run()
    assert replayed


def test_a_campaign_keeps_out_of_another_campaigns_folder_and_says_a_changed_case(tmp_path, monkeypatch):
    import dataclasses
    import io

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.config import apply_overrides
    from calib.doe import load_doe
    from calib.errors import CalibError
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    first = Campaign(
        doe, tmp_path, quiet=True, executor=_PileModel(), command="calib run smoke/doe_aor --set x=1"
    )
    first.run()
    assert first.store.get_meta("command") == "calib run smoke/doe_aor --set x=1"
    other = dataclasses.replace(doe, name="kure2021")
    concluded = first.store.get_meta("concluded")
    with pytest.raises(CalibError, match="holds the store of campaign 'smoke-aor-mu_r'"):
        Campaign(other, tmp_path, quiet=True, executor=_PileModel(), retry_timeouts=True).run()
    assert first.store.get_meta("concluded") == concluded  # refused before anything was written
    # a store named before names were plain is the campaign its renamed doe resumes
    first.store.set_meta("doe", {"name": "smoke aor mu_r", "source": str(doe.source)})
    Campaign(
        dataclasses.replace(doe, name="smoke-aor-mu_r"), tmp_path, quiet=True, executor=_PileModel()
    ).run()
    # the same campaign with another friction (a forgotten --set): said before it runs
    changed = dataclasses.replace(doe, case=apply_overrides(doe.case, {"sand_sand.friction": 0.45}))
    again = Campaign(changed, tmp_path, executor=_PileModel())
    again.progress.stream = io.StringIO()
    again.run()
    assert (
        "the case differs from the one this store last ran (sand_sand.friction"
        in again.progress.stream.getvalue()
    )


def test_ctrl_c_stores_the_runs_that_finished_but_were_not_yet_stored(tmp_path, monkeypatch):
    # interrupted while the first result is shown, the second (done too) would be run
    # again whole on resume: a pass of an hour or more, its checkpoints already gone
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.store import CampaignState

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    c = Campaign(doe, tmp_path, quiet=True, executor=_PileModel(), jobs=2)
    shown = []

    def interrupted(rec):
        shown.append(rec.key)
        raise KeyboardInterrupt

    monkeypatch.setattr(c.batches, "_show", interrupted)
    with pytest.raises(KeyboardInterrupt):
        c.run()
    assert len(shown) == 1 and c.store.finished_count() >= 2
    assert c.store.state() is CampaignState.STOPPED and c.store.get_meta("stopped_by") == "interrupt"


def test_finished_runs_a_same_case_no_longer_keys_are_said_not_reused(tmp_path, monkeypatch):
    # a store resumed where the same case renders other bytes (another CPU's floating
    # point was seen to) would run every finished pass again without a word
    import io

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    same = Campaign(doe, tmp_path, executor=_PileModel())
    same.progress.stream = io.StringIO()
    same.run()
    assert "are not reused" not in same.progress.stream.getvalue()
    monkeypatch.setattr(campaign_mod, "run_key", lambda case: "rendered-elsewhere")
    moved = Campaign(doe, tmp_path, executor=_PileModel())
    moved.progress.stream = io.StringIO()
    moved._open_store()
    said = moved.progress.stream.getvalue()
    assert f"the store's finished runs of {', '.join(doe.conditions)} are not reused" in said, said
    assert "the base case is the same" in said


def test_derived_campaigns_share_a_cache_folder_and_labels_are_no_case_change(tmp_path, monkeypatch):
    import dataclasses

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.campaign.checks import case_changes
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    # a diagnosis's tables: derived campaigns of other names, runs cached by key in one folder
    for name in ("diagnosis-baseline", "diagnosis-signatures"):
        d = dataclasses.replace(doe, name=name)
        Campaign(d, tmp_path, quiet=True, executor=_PileModel(), shared_folder=True).run()
    # a label or a default spelt out decides no run, so it is no change
    data = doe.case.data
    assert case_changes({**data, "description": "edited"}, data) == []
    stated = {k: v for k, v in data.items() if k != "run"}  # as a calib before that section had stored it
    assert case_changes(stated, data) == []


class _BinModel(_PileModel):
    """_PileModel whose runs stand on beds: seed 1's runs on b1, every other seed on a
    bed of its own (a verification seed's)."""

    def submit(self, fn, store_path, key, job):
        f = super().submit(fn, store_path, key, job)
        seed = job.case_data["particles"]["seed"]
        f.result()["measures"]["bed_id"] = "b1" if seed == 1 else f"b{seed}"
        return f


def test_mirror_beds_packs_each_shared_bed_and_a_new_machine_unpacks_it(tmp_path, monkeypatch):
    import json

    import calib.campaign.checks as campaign_mod
    from calib.beds import BED_DUMP, BED_RECORD, BED_RESTART, bed_made
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    for name in ("b1", "b501"):
        bed = tmp_path / "machine1" / "beds" / name
        (bed / "post").mkdir(parents=True)
        (bed / BED_RECORD).write_text(json.dumps({"surface_m": 0.1}))
        (bed / BED_RESTART).write_bytes(b"restart")
        (bed / BED_DUMP).write_text("dump")
    mirror = tmp_path / "results"
    Campaign(
        doe, tmp_path / "machine1", quiet=True, executor=_BinModel(), mirror=mirror, mirror_beds=True
    ).run()
    # the search's bed, which its runs share, is packed; a verification seed's own is not
    assert (mirror / "beds" / "b1" / "bed.restart.xz").is_file()
    from calib.store import STORE_FILE, Store

    on = [
        r.measures.get("bed_id") for r in Store(tmp_path / "machine1" / STORE_FILE, readonly=True).records()
    ]
    assert on.count("b1") >= 2 and on.count("b501") == 1
    assert not (mirror / "beds" / "b501" / "bed.restart.xz").exists()
    again = Campaign(doe, tmp_path / "machine2", quiet=True, executor=_PileModel(), mirror=mirror)
    assert again.restored and again.unpacked == ["b1"] and bed_made(tmp_path / "machine2" / "beds" / "b1")


def test_a_changed_base_value_of_a_searched_key_that_moves_the_beds_is_refused(tmp_path):
    """Beds are poured at the base values of searched keys, and run keys hold only the run's
    own values: a base E changed since the stored runs would put new runs on other beds
    under the same keys. The tool's speed is not in the bed: its base may change."""
    import dataclasses

    from calib.campaign.checks import check_bed_base
    from calib.config import load_case
    from calib.doe import load_doe
    from calib.errors import ConfigError

    doe_file = tmp_path / "doe.yaml"
    doe_file.write_text(
        "name: beds\ncase: smoke/sandbin\nparameters:\n  E: {bounds: [1.0e+6, 1.0e+7], scale: log}\n"
        "  tool.speed_m_s: {bounds: [0.05, 0.2]}\n"
        "targets:\n  - {measure: draught_N, mean: 20, sd: 1}\nbudget: 4\n"
    )
    doe = load_doe(doe_file)
    stored = load_case("smoke/sandbin").data
    check_bed_base(stored, doe, tmp_path)  # the same base: nothing to say
    tool = dataclasses.replace(doe, case=doe.case.with_values({"tool.speed_m_s": 0.15}))
    check_bed_base(stored, tool, tmp_path)  # not in the fill deck: the same beds
    moved = dataclasses.replace(doe, case=doe.case.with_values({"E": 3.0e6}))
    with pytest.raises(ConfigError, match="base value of searched parameter E is 3e[+]06 here") as e:
        check_bed_base(stored, moved, tmp_path)
    assert "parameters.E" in str(e.value) and "new --out" in str(e.value)


def test_a_second_campaign_in_a_busy_folder_is_refused(tmp_path, monkeypatch):
    """Two calib run on one folder would claim each other's running rows and run the same
    simulations in the same run folders: the second is refused while the first holds it."""
    import subprocess
    import sys
    import time

    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CalibError
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    holder = subprocess.Popen(  # another process holding the folder, as a running calib run does
        [
            sys.executable,
            "-c",
            "import sys, time; from pathlib import Path; "
            "from calib.campaign.lock import folder_lock\n"
            "with folder_lock(Path(sys.argv[1])):\n    print('held', flush=True); time.sleep(60)",
            str(tmp_path),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(CalibError, match=r"another calib run is working on .* \(pid \d+ on "):
            Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run()
    finally:
        holder.kill()
        holder.wait()
    time.sleep(0.1)
    assert (
        Campaign(doe, tmp_path, quiet=True, executor=_PileModel()).run().started > 0
    )  # a killed holder frees it


def test_a_pass_that_goes_on_from_its_checkpoint_runs_first(tmp_path, monkeypatch):
    """A resumed campaign submits the killed pass with a checkpoint before the untouched
    ones: cut again, it would otherwise leave two passes half done."""
    import calib.campaign.batch as batch_mod
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.campaign.specs import RunSpec
    from calib.doe import load_doe
    from calib.identity import run_key
    from calib.resources import cases_dir

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, quiet=True, executor=_PileModel())
    camp._open_store()
    specs = [RunSpec({"mu_r": m}, "fast_lift", 1, "design", i) for i, m in enumerate((0.1, 0.2, 0.3))]
    third = run_key(doe.case_for("fast_lift", specs[2].point, 1))
    monkeypatch.setattr(batch_mod, "resume_share", lambda run_dir: 0.4 if run_dir.name == third else None)
    camp.run_specs(specs)
    assert [m for m, _ in camp.batches.executor.seeds] == [0.3, 0.1, 0.2]


class _DraughtModel(_PileModel):
    """Answers every bin run at once with a draught (N) from its seed; counts the runs."""

    def submit(self, fn, store_path, key, job):
        from concurrent.futures import Future

        seed = job.case_data["particles"]["seed"]
        self.seeds.append((0.0, seed))
        f = Future()
        f.set_result(completed(600.0) | {"measures": {"draught_N": 40.0 + seed}})
        return f

    def shutdown(self):
        pass


def test_conditions_with_one_set_of_decks_are_one_simulation_per_seed(tmp_path, monkeypatch):
    # a table of predictions whose two conditions differ in a key the box tool never reads
    # (katinas2025's O1 and O2 are one mesh): one run per seed, its result given to both
    import calib.campaign.checks as campaign_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe

    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    from tests_support import twin_doe

    doe_file = twin_doe(tmp_path)
    model = _DraughtModel()
    Campaign(load_doe(doe_file), tmp_path / "c", quiet=True, executor=model).run()
    assert sorted(s for _, s in model.seeds) == [1, 2]  # one simulation per seed
    recs = {
        (r.condition, r.replicate): r for r in Campaign(load_doe(doe_file), tmp_path / "c").store.records()
    }
    for seed in (1, 2):
        src, twin = recs[("w0", seed)], recs[("w2", seed)]
        assert twin.key != src.key and twin.measures["draught_N"] == src.measures["draught_N"]
        assert twin.measures["simulated_by"] == src.key and twin.run_dir == src.run_dir
        assert "one simulation with w0" in twin.message and not twin.wall_s
        assert twin.measures["wall_s"] == 0.0 and twin.started == src.started  # not counted twice
    # the store keeps run folders relative to the campaign folder, a shared one too
    import sqlite3

    with sqlite3.connect(tmp_path / "c" / "campaign.sqlite") as db:
        assert all(not d.startswith("/") for (d,) in db.execute("SELECT run_dir FROM runs"))
    # resumed, nothing runs again
    again = Campaign(load_doe(doe_file), tmp_path / "c", quiet=True, executor=model).run()
    assert again.started == 0 and len(model.seeds) == 2
    # a run that has its own result keeps it: both ran where the twins were not known
    import calib.campaign.batch as batch_mod

    monkeypatch.setattr(batch_mod, "deck_twins", lambda doe: {})
    Campaign(load_doe(doe_file), tmp_path / "own", quiet=True, executor=_DraughtModel()).run()
    monkeypatch.undo()
    monkeypatch.setattr(campaign_mod, "preflight_doe", lambda doe: None)
    Campaign(load_doe(doe_file), tmp_path / "own", quiet=True, executor=model).run()
    own = [r for r in Campaign(load_doe(doe_file), tmp_path / "own").store.records() if r.condition == "w2"]
    assert len(own) == 2 and all("simulated_by" not in r.measures and r.wall_s == 600.0 for r in own)


def test_conditions_apart_in_what_is_read_or_where_the_tool_sits_are_never_twins(tmp_path):
    from calib.doe import load_doe
    from calib.resources import cases_dir
    from calib.simulation import deck_twins

    case = (cases_dir() / "smoke" / "sandbin.yaml").resolve()
    for extra in ("tool.depth_from: bed", "measure.window_m: [0.06, 0.12]"):
        key, value = extra.split(": ")
        other = "path" if key == "tool.depth_from" else "[0.05, 0.12]"
        doe_file = tmp_path / "doe.yaml"
        doe_file.write_text(
            f"name: apart\ncase: {case}\n"
            "conditions:\n"
            f"  w0: {{tool.kind: ripper, tool.element: O1, {key}: {value}}}\n"
            f"  w2: {{tool.kind: ripper, tool.element: O2, {key}: {other}}}\n"
            "targets:\n  - {measure: draught_N, condition: w0, mean: 41.0, sd: 1.0}\n"
            "design: {kind: table, table: [{}]}\noptimiser: {kind: none}\nbudget: 2\n"
        )
        assert deck_twins(load_doe(doe_file)) == {}, extra


def test_time_left_counts_a_resumed_pass_at_its_whole_length(tmp_path):
    # a pass that went on from a checkpoint at 65 % ends minutes after the start; the
    # passes still to run take its whole wall time, not those minutes
    from calib.progress import CampaignProgress
    from calib.store import RunRecord

    buf = io.StringIO()
    p = CampaignProgress(budget=10, stream=buf)
    p.start("sandbin", 1, 0, tmp_path)
    p.t0 -= 1800.0  # 30 min in
    rec = RunRecord("k", 0, "design", "O3", 1, {}, "completed", {"draught_N": 42.2}, "", 5600.0, "r")
    p.update(1, rec, None, 0)
    assert "5600 s/run, about 840 min left" in buf.getvalue()


def test_a_doe_whose_targets_changed_since_its_campaign_ran_is_named():
    from calib.campaign.checks import changed_targets
    from calib.doe import load_doe
    from calib.resources import cases_dir

    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    ran = [{"measure": "angle_deg", "condition": "fast_lift", "mean": 26.0, "sd": 0.5}]
    assert changed_targets(ran, doe) == [] and changed_targets(None, doe) == []
    edited = [
        {**ran[0], "mean": 30.0},
        {"measure": "pile_height_m", "condition": "fast_lift", "mean": 0.05, "sd": 0.01},
    ]
    assert changed_targets(edited, doe) == [
        "angle_deg@fast_lift: 30 ± 0.5 -> 26 ± 0.5",
        "pile_height_m@fast_lift: 0.05 ± 0.01 -> no target",
    ]
