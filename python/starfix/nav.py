"""The navigation Monte Carlo from Python: starfix.nav.Scenario and starfix.nav.monte_carlo.

One row of the `starfix nav` table (the constrained SINS information filter with simulated star-sensor
measurements), its summary as a dict and its time series as numpy arrays, without files.
"""
from ._starfix import nav as _nav

Scenario = _nav.Scenario
MonteCarloResult = _nav.MonteCarloResult
monte_carlo = _nav.monte_carlo

__all__ = ["Scenario", "MonteCarloResult", "monte_carlo"]
