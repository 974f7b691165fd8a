"""Evaluation: derivatives, energy and power (Eqs. 6-8), safety checks, stock routines, reports."""
