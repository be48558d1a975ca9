import pytest

from pmi import FMU


@pytest.fixture(scope="session")
def fmu():
    if not FMU.exists():
        pytest.fail(f"{FMU} is missing: build it with `cargo build --release && target/release/package_fmu`")
    return str(FMU)
