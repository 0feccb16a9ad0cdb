"""What the catalogue raises and warns."""


class CatalogError(RuntimeError):
    """A catalogue entry that cannot be served as registered, or a query that cannot be answered."""


class CatalogWarning(UserWarning):
    """A catalogue file was skipped (it is named in the message)."""
