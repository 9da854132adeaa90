from __future__ import annotations

import threading

import pytest

from calib.config import load_case
from calib.identity import run_key
from calib.resources import cases_dir
from calib.store import SCHEMA, CampaignState, RunState, Store

CASES = cases_dir()


def test_run_key_is_the_hash_of_inputs():
    c = load_case(CASES / "smoke" / "aor.yaml")
    assert run_key(c) == run_key(load_case(CASES / "smoke" / "aor.yaml"))
    assert run_key(c) != run_key(c.with_values({"seed": 2}))
    assert run_key(c) != run_key(c.with_values({"mu_r": 0.15}))


def test_claim_finish_skip(tmp_path):
    s = Store(tmp_path / "c.sqlite")
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={"mu_r": 0.1}, run_dir="r")
    assert s.claim("k1", **kw)
    s.finish("k1", "completed", {"angle_deg": 25.0}, "", 10.0, 9.5)
    assert not s.claim("k1", **kw)  # finished work is skipped
    assert s.claim("k0", **kw) and (s.count(), s.finished_count()) == (2, 1)  # k0 only claimed
    rec = s.get("k1")
    assert rec.ok and rec.measures["angle_deg"] == 25.0 and rec.params == {"mu_r": 0.1}
    # a run left 'running' by a killed campaign is claimed again
    assert s.claim("k2", **kw)
    assert Store(tmp_path / "c.sqlite").claim("k2", **kw)
    s.finish("k2", "failed", {}, "ERROR: Invalid fix style", 1.0, 0.0, failure="liggghts_error")
    t = s.table()
    assert list(t.key) == ["k1", "k2"] and t.loc[1, "message"].startswith("ERROR")
    assert t.loc[1, "failure"] == "liggghts_error"


def test_claimed_runs_are_pending_until_their_process_starts(tmp_path):
    s = Store(tmp_path / "c.sqlite")
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={}, run_dir="r")
    s.claim("k", **kw)
    assert s.get("k").status == RunState.PENDING
    s.start("k", "host:1")
    assert s.get("k").status == RunState.RUNNING


def test_errored_and_lost_runs_run_again_failed_ones_do_not(tmp_path):
    s = Store(tmp_path / "c.sqlite")
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={}, run_dir="r")
    for key, state in (("a", "errored"), ("b", "lost"), ("c", "failed")):
        s.claim(key, **kw)
        s.finish(key, state, {}, "x", 1.0, 0.0)
    assert s.claim("a", **kw) and s.claim("b", **kw) and not s.claim("c", **kw)
    with pytest.raises(ValueError):
        s.finish("a", "incomplete", {}, "", 1.0, 0.0)  # one spelling of a state


def test_timed_out_runs_run_again_only_when_asked(tmp_path):
    """A timeout is the machine's limit: after run.timeout_s is raised, --retry-timeouts
    makes those runs (and no other failure) claimable again."""
    s = Store(tmp_path / "c.sqlite")
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={}, run_dir="r")
    for key, failure in (("slow", "timeout"), ("broken", "liggghts_error")):
        s.claim(key, **kw)
        s.finish(key, "failed", {}, "x", 3600.0, 3599.0, failure=failure)
    assert not s.claim("slow", **kw)
    assert s.retry_timeouts() == 1
    assert s.claim("slow", **kw) and not s.claim("broken", **kw)


def test_old_store_statuses_are_migrated(tmp_path):
    import sqlite3

    p = tmp_path / "old.sqlite"
    old_schema = SCHEMA.replace("    failure TEXT,\n", "")
    with sqlite3.connect(p) as c:
        c.executescript(old_schema)
        for key, st, msg in (
            ("a", "liggghts_error", "ERROR"),
            ("b", "incomplete", "KeyError"),
            ("c", "killed", "worker lost: x"),
        ):
            c.execute("INSERT INTO runs (key, status, message) VALUES (?,?,?)", (key, st, msg))
    s = Store(p)
    got = {r.key: (r.status, r.failure) for r in s.records(finished_only=False)}
    assert got == {"a": ("failed", "liggghts_error"), "b": ("errored", ""), "c": ("lost", "")}


def test_concurrent_claims_start_a_key_once(tmp_path):
    s = Store(tmp_path / "c.sqlite")
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={}, run_dir="r")
    s.claim("k", **kw)
    s.finish("k", "completed", {}, "", 1.0, 1.0)
    wins = []
    threads = [threading.Thread(target=lambda: wins.append(s.claim("k", **kw))) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert wins == [False] * 8 and s.count() == 1


def test_run_key_follows_templates_and_liggghts_not_comments(monkeypatch):
    from calib import runner
    from calib.decks import base as decks

    c = load_case(CASES / "smoke" / "aor.yaml")
    key = run_key(c)
    assert run_key(c.with_values({"name": "another-name"})) == key  # a comment decides nothing
    original = decks._template_text

    def edited(name: str) -> str:
        text = original(name)
        return text + "\nneigh_modify every 2\n" if name == "aor.in" else text

    monkeypatch.setattr(decks, "_template_text", edited)
    assert run_key(c) != key  # a template change reruns
    monkeypatch.setattr(decks, "_template_text", original)
    runner.liggghts_version.cache_clear()
    monkeypatch.setattr(runner, "liggghts_version", lambda executable=None: "LIGGGHTS (Version 9.9)")
    assert run_key(c) != key  # another LIGGGHTS build reruns


def test_run_key_leaves_out_the_timeout_and_keeps_the_ranks():
    """A raised run.timeout_s (docs/doe.md: then --retry-timeouts) reruns only the runs it
    cut off: it is not in the key. MPI ranks change the summation order, so they are."""
    c = load_case(CASES / "smoke" / "aor.yaml")
    assert run_key(c.with_values({"run.timeout_s": 20000.0})) == run_key(c)
    assert run_key(c.with_values({"run.np": 2})) != run_key(c)


def test_run_key_ignores_values_at_their_defaults():
    from calib import config

    c = load_case(CASES / "smoke" / "aor.yaml")
    key = run_key(c)
    # stating a default explicitly is the same run
    assert run_key(c.with_values({"cylinder.weigh_fill": False})) == key
    # a new key added to the schema with a default does not change old keys
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in c.data.items()}
    data["run"]["some_future_key"] = 1
    schema = dict(config.CASE_SCHEMA)
    schema["run"] = config.F({**config.CASE_SCHEMA["run"].kind, "some_future_key": config.F(int, 1)})
    from calib.identity import _stated

    assert _stated(data, schema) == _stated(c.data, config.CASE_SCHEMA)


def test_a_moved_campaign_folder_keeps_its_run_folders(tmp_path):
    import shutil

    a = tmp_path / "a"
    s = Store(a / "campaign.sqlite")
    s.claim(
        "k", trial=0, phase="design", condition="c", replicate=1, params={}, run_dir=str(a / "runs" / "k")
    )
    s.finish("k", "completed", {}, "", 1.0, 1.0)
    shutil.move(a, tmp_path / "b")
    rec = Store(tmp_path / "b" / "campaign.sqlite").get("k")
    assert rec.run_dir == str(tmp_path / "b" / "runs" / "k")


def test_fields_that_became_required_keep_old_run_keys():
    # E, friction and rolling resistance have no default any more, but a run key still
    # leaves out the values they had as defaults, so stores made before stay valid
    from calib.config import CASE_SCHEMA
    from calib.identity import _stated

    c = load_case(CASES / "smoke" / "aor.yaml")
    stated = _stated(c.with_values({"E": 1.7e6, "sand_sand.friction": 0.7}).data, CASE_SCHEMA)
    assert "youngs_modulus_Pa" not in stated.get("material", {})
    assert "friction" not in stated.get("sand_sand", {})
    stated = _stated(c.with_values({"E": 2.0e6}).data, CASE_SCHEMA)
    assert stated["material"]["youngs_modulus_Pa"] == 2.0e6


def test_a_measure_of_one_test_reruns_only_that_test(monkeypatch):
    from calib import measures

    pile, plough = load_case(CASES / "smoke" / "aor.yaml"), load_case(CASES / "smoke" / "plough.yaml")
    keys = run_key(pile), run_key(plough)
    monkeypatch.setitem(measures.MEASURES_VERSION_BY_TEST, "plough", 99)
    assert run_key(pile) == keys[0] and run_key(plough) != keys[1]


def test_a_readonly_store_leaves_a_committed_file_as_it_was(tmp_path):
    import sqlite3

    db = tmp_path / "campaign.sqlite"
    st = Store(db)
    assert st.state() is None  # never run
    st.set_state(CampaignState.FINISHED)
    with sqlite3.connect(db) as c:
        c.execute("PRAGMA journal_mode=DELETE")  # as scripts/publish_results.py commits it
    before = db.read_bytes()
    ro = Store(db, readonly=True)
    assert ro.get_meta("state") == "finished" and ro.state() is CampaignState.FINISHED and ro.records() == []
    assert db.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["campaign.sqlite"]


def test_publishing_copies_each_beds_record_but_not_its_restart(tmp_path):
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "publish_results.py"
    spec = importlib.util.spec_from_file_location("publish_results", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    bed = tmp_path / "out" / "beds" / "abc"
    bed.mkdir(parents=True)
    (bed / "bed.json").write_text('{"outcome": {"wall_s": 60.0}}')
    (bed / "bed.restart").write_bytes(b"\0" * 10)
    Store(tmp_path / "out" / "campaign.sqlite")
    mod.copy_campaign(tmp_path / "out", tmp_path / "res")  # what the script (and --mirror) copies
    assert sorted(p.name for p in (tmp_path / "res" / "beds" / "abc").iterdir()) == ["bed.json"]
    assert (tmp_path / "res" / "campaign.sqlite").is_file()


def test_a_copy_over_a_mirror_is_not_read_through_a_stale_wal(tmp_path):
    """A writable open of a mirror can leave its -wal beside it; the next copy must not be
    read with those pages laid over it (a malformed or stale store)."""
    import shutil
    import sqlite3

    from calib.store import copy_store

    src, mirror = Store(tmp_path / "a.sqlite"), tmp_path / "m.sqlite"
    src.set_meta("x", 1)
    copy_store(src.path, mirror)
    c = sqlite3.connect(mirror)
    c.execute("PRAGMA journal_mode=WAL")
    c.execute("PRAGMA wal_autocheckpoint=0")
    c.execute("UPDATE meta SET value='\"stale\"' WHERE name='x'")
    c.commit()
    shutil.copy(tmp_path / "m.sqlite-wal", tmp_path / "kept")
    c.close()
    shutil.copy(tmp_path / "kept", tmp_path / "m.sqlite-wal")  # left behind, as by a crash
    src.set_meta("x", 2)
    copy_store(src.path, mirror)
    assert Store(mirror, readonly=True).get_meta("x") == 2
    assert not (tmp_path / "m.sqlite-wal").exists()


def test_a_worker_on_another_host_leaves_the_store_to_the_client(tmp_path, monkeypatch):
    """SQLite's WAL is not safe from other hosts over a shared filesystem: a worker writes
    the running state only on the store's host; who ran the job and when comes back with
    the result, for the client to store."""
    import socket

    from tests_support import completed

    import calib.executors as ex
    from calib.executors import RunJob, execute_claimed
    from calib.store import Store

    monkeypatch.setattr(ex, "execute_run", lambda *a: completed(1.0))
    st = Store(tmp_path / "campaign.sqlite")
    kw = dict(trial=0, phase="design", condition="c", replicate=1, params={}, run_dir=str(tmp_path / "r"))
    for key, host in (("here", socket.gethostname()), ("there", "another-host")):
        st.claim(key, **kw | {"run_dir": str(tmp_path / key)})
        job = RunJob({}, None, str(tmp_path / key), str(tmp_path / "beds"), {}, 1, None, host)
        res = execute_claimed(str(st.path), key, job)
        assert res["status"] == "completed" and res["worker"].startswith(socket.gethostname())
        assert st.get(key).status == ("running" if key == "here" else "pending")
        st.finish(key, "completed", {}, "", 1.0, 1.0, worker=res["worker"], started=res["started"])
    with st._conn() as c:
        rows = dict(c.execute("SELECT key, worker FROM runs").fetchall())
    assert rows["there"] == res["worker"] and rows["here"].startswith(socket.gethostname())


@pytest.mark.parametrize(
    "content, words",
    [
        (b"", "an empty file, not a calib store"),
        (bytes(range(256)) * 16, "not a calib store (not an SQLite file)"),
    ],
    ids=["empty", "random bytes"],
)
def test_a_file_that_is_no_store_is_refused_by_its_own_name_for_reading_writing_and_copying(
    tmp_path, content, words
):
    from calib.errors import CalibError
    from calib.store import copy_store

    bad = tmp_path / "campaign.sqlite"
    bad.write_bytes(content)
    for open_it in (
        lambda: Store(bad, readonly=True),
        lambda: Store(bad),  # an empty file is not made into an empty store either
        lambda: copy_store(bad, tmp_path / "copy" / "campaign.sqlite"),  # the dry run's scratch copy
    ):
        with pytest.raises(CalibError) as err:
            open_it()
        assert str(bad) in str(err.value) and words in str(err.value)
    assert bad.read_bytes() == content


def test_a_store_edited_into_invalid_json_is_named_not_a_crash(tmp_path):
    import sqlite3

    from calib.errors import CalibError

    db = tmp_path / "c.sqlite"
    s = Store(db)
    kw = dict(trial=0, phase="design", condition="default", replicate=1, params={"mu_r": 0.1}, run_dir="r")
    s.claim("k1", **kw)
    s.finish("k1", "completed", {"angle_deg": 25.0}, "", 10.0, 9.5)
    s.set_meta("declared", {"mu_r": 0.1})
    with sqlite3.connect(db) as c:
        c.execute("UPDATE runs SET measures='{\"angle_deg\": 25,' WHERE key='k1'")
        c.execute("UPDATE meta SET value='{bad' WHERE name='declared'")
    with pytest.raises(CalibError, match=r"c.sqlite: the measures of run k1 is not valid JSON"):
        s.get("k1")
    with pytest.raises(CalibError, match=r"the meta value 'declared' is not valid JSON .*restore it"):
        s.get_meta("declared")
    with sqlite3.connect(db) as c:  # a state calib never writes would drop out of every count
        c.execute("UPDATE runs SET measures='{}', status='done' WHERE key='k1'")
    with pytest.raises(CalibError, match=r"run k1 has state 'done', which calib never writes"):
        s.records()
