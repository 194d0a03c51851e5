"""Symbolic layer: the model, its regions and fields, saltation, grazing and sliding (SymPy only).

This package never imports the numeric layer.
"""
