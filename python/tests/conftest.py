import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get(
    "DHOSMC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def paper_toml():
    return str(SOURCE_DIR / "examples" / "paper.toml")


@pytest.fixture
def cli():
    path = os.environ.get("DHOSMC_CLI", str(SOURCE_DIR / "build" / "dhosmc"))
    if not os.path.exists(path):
        pytest.skip("the dhosmc CLI is not built")
    return path
