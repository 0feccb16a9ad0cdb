"""Figures and tables of every stage: figures return a matplotlib Figure, tables return text; nothing here knows physics or files."""
