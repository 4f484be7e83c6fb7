"""The Ray backend (agents/distributed.py): the same rows as the local run, on a local Ray instance."""

import pytest

from hev_agents.benchmark import run_benchmark
from hev_agents.cli import main
from hev_env.errors import ConfigError

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    yield
    ray.shutdown()


def _without_wall_time(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_the_benchmark_on_ray_gives_the_local_rows(local_ray):
    kwargs = dict(controllers=["rule", "ecms"], cycles=["stop_and_go"], soc_initials=(0.55, 0.65))
    seen = []
    on_ray = run_benchmark(**kwargs, backend="ray", progress=seen.append)
    local = run_benchmark(**kwargs, workers=1)
    assert _without_wall_time(on_ray) == _without_wall_time(local) and len(local) == 4
    assert sorted(seen) == ["stop_and_go from SOC 0.55", "stop_and_go from SOC 0.65"]


def test_a_failed_task_raises_its_own_error_here(local_ray):
    """The results come back in order; a task's ConfigError is raised here as a ConfigError."""
    from hev_agents.distributed import ray_map
    from hev_env import load_cycle

    assert [c.name for c in ray_map(load_cycle, ["udds", "hwfet", "nedc"])] == ["udds", "hwfet", "nedc"]
    with pytest.raises(ConfigError, match="unknown cycle 'ftp57'") as info:
        ray_map(load_cycle, ["udds", "ftp57", "hwfet"])
    assert "\n" not in str(info.value)  # the message, not the remote traceback: the CLI prints one line


def test_bad_backend_options_are_one_line(capsys):
    assert main(["benchmark", "--cycles", "stop_and_go", "--address", "ray://nowhere:10001"]) == 2
    assert "--address is for --backend ray" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="backend 'spark' is not allowed"):
        run_benchmark(["rule"], ["stop_and_go"], backend="spark")
