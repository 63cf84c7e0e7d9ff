# SPDX-License-Identifier: MIT
"""Verification: analytical curves, studies that run both methods, and the report."""

__all__: list[str] = []
