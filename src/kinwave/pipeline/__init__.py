"""The pipeline around the physics: the one stage wrapper, the report, the ``kinwave`` command."""
