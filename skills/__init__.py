"""Manipulation skills: simulation, scripted expert, datasets (and, later, learned policies)."""
