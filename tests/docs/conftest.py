"""The ``slow`` marker (tests of more than about 10 s; ``pytest -m "not slow"`` skips them)."""


def pytest_configure(config):  # noqa: D103
    config.addinivalue_line("markers", "slow: takes more than about 10 s")
