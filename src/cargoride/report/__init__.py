"""Figures and reports; they plot results and compute nothing of their own."""
