"""The typed schema of each stage config: ``kinwave.pipeline.schemas.<config name>`` holds the dataclass
``Config``, exactly the resolved config (``ref:`` values replaced) that a stage composed from
``conf/<config name>.yaml`` receives; the shared parts are ``paper`` (conf/paper.yaml), ``base``
(the keys conf/base/hydra.yaml adds) and ``analysis.*`` (the groups conf/analysis/*.yaml).

The stage wrapper checks every config against its schema (:func:`kinwave.io.config_schema.validate`)
before the stage runs. The schemas hold types and ranges only; every number stays in conf/.
"""

from __future__ import annotations

import importlib


def schema_for(config_name: str) -> type | None:
    """The ``Config`` dataclass of ``conf/<config_name>.yaml``; None when this package has no module
    of that name, or one without a ``Config`` (a config outside this repository's conf/, such as a
    test's toy stage, or a part such as ``paper``)."""
    module = f"{__name__}.{config_name}"
    try:
        return getattr(importlib.import_module(module), "Config", None)
    except ModuleNotFoundError as exc:
        if exc.name == module:
            return None
        raise
