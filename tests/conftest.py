import pytest

from hev_env import Plant, load_vehicle


@pytest.fixture(scope="session")
def escape():
    return load_vehicle("escape_hybrid_2005")


@pytest.fixture(scope="session")
def prius():
    return load_vehicle("prius_2010")


@pytest.fixture
def plant(escape):
    return Plant(escape)
