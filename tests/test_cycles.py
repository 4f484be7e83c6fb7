"""Drive cycles: the built-in schedules and the checks on user files."""

import numpy as np
import pandas as pd
import pytest

from hev_env import ConfigError
from hev_env.cycles import cycle_names, load_cycle


@pytest.mark.parametrize("name, duration, distance, tol", [("udds", 1369, 11.99, 0.01), ("hwfet", 765, 16.51, 0.01),
                                                        ("ftp75", 1874, 17.77, 0.01), ("wltc", 1800, 23.27, 0.01),
                                                        ("nedc", 1179, 11.01, 0.02)])
def test_standard_schedules(name, duration, distance, tol):
    """The figures of the provenance note: UDDS 11.99 km / 1369 s, HWFET 16.51 km / 765 s,
    FTP-75 without the soak 17.77 km / 1874 s, WLTC class 3b 23.27 km / 1800 s, NEDC 11.01 km."""
    c = load_cycle(name)
    assert c.duration_s == duration
    assert c.distance_km == pytest.approx(distance, abs=tol)


def test_wltc_is_the_class_3b_table():
    """The JRC wltp package's checksum of class 3b: the speeds in km/h sum to 83758.6; the
    extra-high phase peaks at 131.3 km/h."""
    c = load_cycle("wltc")
    assert float(np.sum(c.speed_mps[np.isclose(c.time_s % 1.0, 0.0)]) * 3.6) == pytest.approx(83758.6, abs=0.5)
    assert c.speed_mps.max() * 3.6 == pytest.approx(131.3, abs=0.1)


def test_ftp75_repeats_the_first_505_s_of_udds():
    udds, ftp = load_cycle("udds"), load_cycle("ftp75")
    np.testing.assert_array_equal(ftp.speed_mps[1370:], udds.speed_mps[1:506])


@pytest.mark.parametrize("name", ["stop_and_go", "wot_0_60_0"])
def test_synthetic_cycles_are_whole_seconds_and_sane(name):
    c = load_cycle(name)
    assert float(c.duration_s).is_integer()
    assert np.all(np.abs(np.diff(c.speed_mps) / np.diff(c.time_s)) <= 10.0)
    assert c.speed_mps[0] == 0.0 and c.speed_mps[-1] == 0.0


def test_stop_and_go_is_two_to_four_minutes_of_launches():
    c = load_cycle("stop_and_go")
    assert 120 <= c.duration_s <= 240
    stops = np.sum((c.speed_mps[1:] == 0) & (c.speed_mps[:-1] > 0))
    assert stops == 6 and 10.0 <= c.max_speed_mps <= 20.0


def test_wot_reaches_sixty_mph():
    assert load_cycle("wot_0_60_0").max_speed_mps == pytest.approx(26.8224)


def _write(tmp_path, frame, name="c.csv"):
    path = tmp_path / name
    frame.to_csv(path, index=False)
    return path


def test_user_csv_round_trip(tmp_path):
    frame = pd.DataFrame({"time_s": [0, 1, 2, 3], "speed_mps": [0, 1, 2, 0], "grade": [0, 0.01, 0.02, 0]})
    c = load_cycle(_write(tmp_path, frame))
    assert c.name == "c" and c.duration_s == 3 and c.grade[2] == 0.02


@pytest.mark.parametrize("frame, message", [
    ({"time_s": [0, 1, 1, 2], "speed_mps": [0, 1, 2, 0]}, "line 4: time_s = 1.0 does not increase"),
    ({"time_s": [0, 1, 2], "speed_mps": [0, -1, 0]}, "line 3: speed_mps = -1.0 is negative"),
    ({"time_s": [0, 1, 2], "speed_mps": [0, float("nan"), 0]}, "line 3: speed_mps = nan is not a finite number"),
    ({"time_s": [0, 1, 2], "speed_mps": [0, 30, 0]}, "acceleration 30.00 m/s"),
    ({"time_s": [0, 1, 2], "speed": [0, 1, 0]}, "missing column"),
    ({"time_s": [1, 2, 3], "speed_mps": [0, 1, 0]}, "must start at time_s = 0"),
    ({"time_s": [0, 1, 2], "speed_mps": [0, 1, 0], "grade": [0, 0.5, 0]}, "grade = 0.5"),
])
def test_bad_user_cycles_are_named(tmp_path, frame, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")):
        load_cycle(_write(tmp_path, pd.DataFrame(frame)))


def test_unknown_cycle_suggests_a_name():
    with pytest.raises(ConfigError, match="did you mean 'hwfet'"):
        load_cycle("hwfett")
    assert "ftp75" in cycle_names()


def test_user_parquet(tmp_path):
    pytest.importorskip("pyarrow")
    frame = pd.DataFrame({"time_s": [0.0, 1.0, 2.0], "speed_mps": [0.0, 2.0, 0.0]})
    path = tmp_path / "route.parquet"
    frame.to_parquet(path)
    assert load_cycle(path).distance_km == pytest.approx(0.002)


def test_a_random_cycle_is_named_by_its_seed():
    a, b = load_cycle("synthetic:7"), load_cycle("synthetic:7")
    assert a.name == "synthetic_7" and np.array_equal(a.speed_mps, b.speed_mps)
    assert not np.array_equal(a.speed_mps[:600], load_cycle("synthetic:8").speed_mps[:600])
    for bad in ("synthetic:x", "synthetic:", "synthetic:-1", "urban:x"):
        with pytest.raises(ConfigError, match="whole number"):
            load_cycle(bad)
    urban = load_cycle("urban:7")
    assert urban.name == "urban_7" and not np.array_equal(urban.speed_mps[:600], a.speed_mps[:600])


def _character(c) -> tuple[float, float, float]:
    """(mean speed [km/h], stops per km, share of the time at rest) of a 1 Hz cycle."""
    v = c.speed_mps
    km = v.sum() / 1000.0
    return v.mean() * 3.6, np.sum((v[1:] < 0.1) & (v[:-1] >= 0.1)) / km, float(np.mean(v < 0.1))


def test_urban_random_cycles_have_the_city_schedules_character():
    """Over 20 draws each, urban cycles are slow and stop-dense like the UDDS (31.5 km/h, 1.4
    stops/km, 19 % at rest), the mixed ones fast and sparse (mostly highway)."""
    from hev_env.cycles.synthetic import URBAN, synthetic_cycle

    udds = _character(load_cycle("udds"))
    assert udds == pytest.approx((31.5, 1.42, 0.19), abs=0.01)
    urban = np.array([_character(synthetic_cycle(np.random.default_rng(seed), style=URBAN)) for seed in range(20)])
    mixed = np.array([_character(synthetic_cycle(np.random.default_rng(seed))) for seed in range(20)])
    assert 20.0 < urban[:, 0].mean() < 35.0 and 1.0 < urban[:, 1].mean() < 2.0 and 0.15 < urban[:, 2].mean() < 0.3
    assert mixed[:, 0].mean() > 50.0 and mixed[:, 1].mean() < 0.4 and mixed[:, 2].mean() < 0.1
    for seed in range(5):
        c = synthetic_cycle(np.random.default_rng(seed), style=URBAN)
        v, accel = c.speed_mps, np.diff(c.speed_mps)
        assert v[0] == 0.0 and v[-1] == 0.0 and v.max() <= 25.0 + 3.0 and np.all(np.abs(accel) <= 1.5 + 1.2)


def test_random_training_cycles_are_reproducible_and_mix_city_and_highway():
    from hev_env.cycles.synthetic import SPECIFIC_POWER_W_PER_KG, synthetic_cycle

    a, b = synthetic_cycle(np.random.default_rng(7)), synthetic_cycle(np.random.default_rng(7))
    np.testing.assert_array_equal(a.speed_mps, b.speed_mps)
    highway_share = []
    for seed in range(12):
        c = synthetic_cycle(np.random.default_rng(seed))
        v, accel = c.speed_mps, np.diff(c.speed_mps)
        assert 600 <= c.duration_s <= 1500 + 3000 and v[0] == 0.0 and v[-1] == 0.0
        assert np.all(np.diff(c.time_s) == 1.0) and v.max() < 36.0
        assert accel.max() <= 1.5 + 0.7 and accel.min() >= -1.5 - 0.7  # ramps, plus the wander's steps
        ramp = (accel > 0.7) & (v[:-1] > 1.0)  # launches obey the specific-power bound
        assert np.all(v[:-1][ramp] * accel[ramp] <= SPECIFIC_POWER_W_PER_KG + 1e-9)
        highway_share.append(np.mean(v > 20.0))
        assert np.mean((v > 0.5) & (v < 20.0)) > 0.1  # every draw has city driving
    assert min(highway_share) < 0.4 and max(highway_share) > 0.6  # city-heavy and highway-heavy draws


def test_the_mixed_random_cycles_are_the_draws_they_always_were():
    """The mixed style's draws are fixed: README figures and trained policies' validation cycles
    (synthetic:1001 ...) name them by seed."""
    import hashlib

    digest = hashlib.sha256(load_cycle("synthetic:7").speed_mps.tobytes()).hexdigest()[:16]
    assert digest == "ccfb50f190338448"
