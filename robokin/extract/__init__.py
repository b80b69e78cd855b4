"""DH tables extracted from URDF serial chains (``robokin dh-from-urdf``)."""
