"""The assignments' source notebooks, installed as package data (homework/README.md)."""
