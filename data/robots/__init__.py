"""The robot models (URDF and JSON sidecars), installed as package data (data/README.md)."""
