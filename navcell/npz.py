"""Reading numpy's .npz archives without trusting them.

Only stored or deflated members are read (numpy writes nothing else; other methods
compress zeros far better than deflate's 1:1032, the bomb's friend). The .npy headers are
parsed here as a Python literal of plain dtypes: never a pickle, never an object array.
A member is read only up to the size its header gives, which the caller checks first, and
must end there. Every problem is an ``ArchiveError`` naming the member.
"""

import ast
import re
import struct
import zipfile
import zlib

import numpy as np

NPY_MAGIC = b"\x93NUMPY"
MAX_HEADER = 1 << 16                   # bytes of an .npy header (numpy writes about 128)
PLAIN_DTYPE = re.compile(r"[<>|=][biuf][1248]")
CHUNK = 1 << 24                        # bytes decompressed at a time
# what zipfile and zlib raise on a damaged archive: they document no single error
ZIP_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, KeyError,
              IndexError, struct.error, OverflowError, NotImplementedError, RuntimeError)


class ArchiveError(Exception):
    def __init__(self, member, what):
        super().__init__(what)
        self.member, self.what = member, what


class Member:
    """One .npy member: ``name`` (without .npy), ``dtype``, ``shape``, ``fortran``."""

    def __init__(self, info, dtype, shape, fortran, data_offset):
        self.info, self.dtype, self.shape, self.fortran = info, dtype, shape, fortran
        self.name = info.filename[:-4]
        self.data_offset = data_offset

    @property
    def nbytes(self):
        count = 1
        for n in self.shape:
            count *= n
        return count * self.dtype.itemsize


def open_archive(stream):
    """A ZipFile on a seekable binary stream; ArchiveError when it is none."""
    head = stream.read(len(NPY_MAGIC))
    stream.seek(0)
    if head == NPY_MAGIC:
        raise ArchiveError(None, "it is a single .npy array, not an archive of them")
    if head.startswith(b"\x80"):
        raise ArchiveError(None, "it is a Python pickle (never unpickled)")
    try:
        return zipfile.ZipFile(stream)
    except ZIP_ERRORS as exc:
        raise ArchiveError(None, f"not a zip archive ({exc})") from None


def members(archive):
    """{name: Member} of the archive's .npy members, their headers read and checked."""
    found = {}
    for info in archive.infolist():
        if not info.filename.endswith(".npy"):
            continue
        name = info.filename[:-4]
        if name in found:
            raise ArchiveError(name, "appears twice in the archive")
        if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            raise ArchiveError(name, f"is compressed by zip method {info.compress_type}; "
                               "numpy writes only stored or deflated members")
        if info.flag_bits & 0x1:
            raise ArchiveError(name, "is encrypted")
        found[name] = _member(archive, info)
    return found


def _member(archive, info):
    name = info.filename[:-4]
    try:
        with archive.open(info) as f:
            lead = f.read(len(NPY_MAGIC) + 2)
            if len(lead) < 8 or lead[:6] != NPY_MAGIC:
                raise ArchiveError(name, "is not an .npy array")
            major = lead[6]
            if major not in (1, 2, 3):
                raise ArchiveError(name, f"has .npy format version {major}, unknown")
            size_bytes = 2 if major == 1 else 4
            size = int.from_bytes(f.read(size_bytes), "little")
            if size > MAX_HEADER:
                raise ArchiveError(name, f"has an .npy header of {size} bytes")
            text = f.read(size)
    except ZIP_ERRORS as exc:
        raise ArchiveError(name, f"cannot be read from the archive ({exc})") from None
    if len(text) < size:
        raise ArchiveError(name, "ends inside its .npy header")
    dtype, shape, fortran = _header(name, text, "utf-8" if major == 3 else "latin-1")
    return Member(info, dtype, shape, fortran, 8 + size_bytes + size)


def _header(name, text, encoding):
    """(dtype, shape, fortran_order) of an .npy header: a dict literal, checked."""
    try:
        header = ast.literal_eval(text.decode(encoding))
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError,
            UnicodeDecodeError):
        raise ArchiveError(name, "has an .npy header that is not a plain dict") from None
    if not isinstance(header, dict) or set(header) != {"descr", "shape", "fortran_order"}:
        raise ArchiveError(name, "has an .npy header without exactly descr, shape and "
                           "fortran_order")
    descr, shape, fortran = header["descr"], header["shape"], header["fortran_order"]
    if not isinstance(descr, str) or not PLAIN_DTYPE.fullmatch(descr):
        raise ArchiveError(name, f"has dtype {descr!r:.40}, not a plain number type (an "
                           "object array would need unpickling, which is never done)")
    if not isinstance(shape, tuple) or len(shape) > 8 or not all(
            type(n) is int and n >= 0 for n in shape):
        raise ArchiveError(name, f"has an .npy shape that is not sizes: {shape!r:.60}")
    if not isinstance(fortran, bool):
        raise ArchiveError(name, "has an .npy fortran_order that is not True or False")
    return np.dtype(descr), shape, fortran


def read(archive, member):
    """The member's array, decompressing exactly its header's size and no more."""
    size = member.nbytes
    data = bytearray(size)
    view = memoryview(data)
    try:
        with archive.open(member.info) as f:
            f.read(member.data_offset)
            done = 0
            while done < size:
                got = f.readinto(view[done:done + CHUNK])
                if not got:
                    raise ArchiveError(member.name, f"ends after {done} of its {size} "
                                       "bytes: the file is truncated")
                done += got
            if f.read(1):
                raise ArchiveError(member.name, "holds more data than its .npy header "
                                   "says")
    except ZIP_ERRORS as exc:
        raise ArchiveError(member.name, f"cannot be read from the archive ({exc})") \
            from None
    array = np.frombuffer(data, member.dtype).reshape(
        member.shape, order="F" if member.fortran else "C")
    if member.dtype.kind == "b":     # a bool byte other than 0 or 1 would confuse & and ~
        return array.view(np.uint8) != 0
    return array.astype(member.dtype.newbyteorder("="), copy=False)
