"""Schemas of the config groups shared by the analysis stages (conf/analysis/*.yaml)."""
