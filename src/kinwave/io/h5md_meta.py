"""The H5MD header every trajectory file of ours carries (https://www.nongnu.org/h5md/h5md.html).

    /h5md                  version [1, 1]
    /h5md/author           name: a person (the configured user)
    /h5md/creator          name, version: the program that wrote the file
    /h5md/modules/units    version [1, 0], system "SI": every ``unit`` attribute is an H5MD unit
                           string (SI symbols with prefixes: "cm", "cm s-1", "s", "Angstrom ps-1")
"""

from __future__ import annotations

import h5py
import numpy as np

from kinwave import __version__


def write_header(fh: h5py.File, *, author: str, creator: str = "kinwave") -> None:
    """Create ``/h5md`` in an open, new file: version, author, creator (with kinwave's version) and
    the units module."""
    h5 = fh.create_group("h5md")
    h5.attrs["version"] = np.array([1, 1], dtype=np.int32)
    h5.create_group("author").attrs["name"] = author
    made_by = h5.create_group("creator")
    made_by.attrs["name"] = creator
    made_by.attrs["version"] = __version__
    units = h5.create_group("modules/units")
    units.attrs["version"] = np.array([1, 0], dtype=np.int32)
    units.attrs["system"] = "SI"
