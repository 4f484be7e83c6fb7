"""The held-out protocol: cycles that share a trace overlap (FTP-75 holds the UDDS), a validation
cycle that overlaps training is refused, a test cycle that does is recorded as not held out."""

import numpy as np
import pandas as pd
import pytest
import yaml

from hev_agents.protocol import overlap, protocol
from hev_env.errors import ConfigError


def test_ftp75_holds_the_udds_and_the_standard_cycles_are_apart():
    assert overlap("udds", "ftp75") and overlap("ftp75", "udds") and overlap("ftp75_hot", "udds")
    for a, b in (("udds", "hwfet"), ("wltc", "nedc"), ("hwfet", "wltc"), ("udds", "stop_and_go"),
                 ("synthetic:1001", "synthetic:1002"), ("udds", "nedc")):
        assert not overlap(a, b), (a, b)
    assert not overlap("synthetic", "synthetic") and not overlap("urban", "udds")  # fresh random draws
    assert not any(overlap(f"urban:{seed}", c) for seed in (1001, 1002, 1003, 1004) for c in ("udds", "ftp75", "nedc"))


def test_a_file_that_copies_part_of_a_cycle_overlaps_it(tmp_path):
    import hev_env

    hwfet = hev_env.load_cycle("hwfet")
    part = slice(200, 400)  # 200 s of the HWFET, at 1 Hz, shifted to start at 0
    frame = pd.DataFrame({"time_s": hwfet.time_s[part] - hwfet.time_s[part][0], "speed_mps": hwfet.speed_mps[part]})
    path = tmp_path / "piece.csv"
    frame.to_csv(path, index=False)
    assert overlap(str(path), "hwfet") and not overlap(str(path), "udds")
    still = tmp_path / "idle.csv"  # two minutes at rest overlap nothing: every cycle has them
    pd.DataFrame({"time_s": np.arange(300.0), "speed_mps": np.zeros(300)}).to_csv(still, index=False)
    assert not overlap(str(still), "udds")


def test_the_record_says_which_test_cycles_are_held_out():
    params = {"env_kwargs": {"cycle": "random", "training_cycles": ["udds", "synthetic"]},
              "validation_cycles": ["synthetic:1"], "eval_cycles": ["ftp75", "hwfet"]}
    record = protocol(params)
    assert record["training_cycles"] == ["udds", "synthetic"] and record["test_cycles"] == ["ftp75", "hwfet"]
    assert record["test_held_out"]["hwfet"] == {"held_out": True}
    assert not record["test_held_out"]["ftp75"]["held_out"] and "udds" in record["test_held_out"]["ftp75"]["why_not"]
    yaml.safe_dump(record)  # plain data


@pytest.mark.parametrize("training, validation, words", [
    (["udds"], ["ftp75"], "overlaps the training cycle 'udds'"),
    (["hwfet"], ["hwfet"], "overlaps the training cycle 'hwfet'"),
])
def test_a_validation_cycle_seen_in_training_is_refused(training, validation, words):
    params = {"env_kwargs": {"cycle": "random", "training_cycles": training}, "validation_cycles": validation,
              "eval_cycles": []}
    with pytest.raises(ConfigError, match=words):
        protocol(params)


def test_a_validation_cycle_inside_a_test_cycle_is_refused():
    params = {"env_kwargs": {"cycle": "stop_and_go"}, "validation_cycles": ["udds"], "eval_cycles": ["ftp75"]}
    with pytest.raises(ConfigError, match="overlaps the test"):
        protocol(params)


def test_the_shipped_protocol_keeps_every_test_cycle_held_out():
    from hev_agents.training import load_hyperparams

    record = protocol(load_hyperparams("ppo", "configs/ppo_protocol.yml"))
    assert set(record["test_cycles"]) >= {"ftp75", "hwfet", "wltc", "nedc"}
    assert all(r["held_out"] for r in record["test_held_out"].values())
    assert not set(record["validation_cycles"]) & set(record["test_cycles"])


def test_a_shared_stretch_off_the_pieces_grid_is_found(tmp_path):
    """130 s of HWFET after a 10 s ramp: the shared trace does not start where a piece of either does."""
    import hev_env

    hwfet = hev_env.load_cycle("hwfet")
    shared = hwfet.speed_mps[(hwfet.time_s >= 137) & (hwfet.time_s < 267)]  # 130 s
    speed = np.concatenate([np.linspace(0.0, shared[0], 11)[:-1], shared])
    path = tmp_path / "shifted.csv"
    pd.DataFrame({"time_s": np.arange(speed.size, dtype=float), "speed_mps": speed}).to_csv(path, index=False)
    assert overlap(str(path), "hwfet")
