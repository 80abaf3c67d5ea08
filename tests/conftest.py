"""Shared fixtures. Robots load once per session; tests keep their own random generators."""

import pytest

import wholebody

ROBOTS = ["atlas", "littledog"]


@pytest.fixture(scope="session", params=ROBOTS)
def robot(request):
    return wholebody.load_robot(request.param)


@pytest.fixture(scope="session")
def atlas():
    return wholebody.load_robot("atlas")


@pytest.fixture(scope="session")
def littledog():
    return wholebody.load_robot("littledog")
