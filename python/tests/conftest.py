"""Shared helpers of the tvcbf Python tests (run with PYTHONPATH=<build>/python)."""

import pathlib

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def fr3_file():
    return str(SOURCE_DIR / "models" / "fr3" / "collision.yaml")
