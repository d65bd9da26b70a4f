"""Plots and rendered animations."""
