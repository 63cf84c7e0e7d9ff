# SPDX-License-Identifier: MIT
"""The stability suite: every test here carries the ``stability`` marker."""

import pytest


def pytest_collection_modifyitems(config, items):
    for item in items:
        if "tests/stability/" in str(item.fspath).replace("\\", "/"):
            item.add_marker(pytest.mark.stability)
