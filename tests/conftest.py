"""Shared fixtures; selects the non-interactive Agg backend for every test."""

import matplotlib

matplotlib.use("Agg")
