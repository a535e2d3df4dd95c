"""Whether a file a compiler wrote is a whole shared library, before it is mapped.

``dlopen`` maps a library's segments from the file; a segment that reaches past the end
of a truncated file is a page with no data behind it, and the first touch of it kills
the process with SIGBUS, which no ``try`` can catch.  So a freshly built library is
checked here first: its headers are read and every loadable segment, the program header
table and the section header table must lie inside the file (ELF; Mach-O's segments
likewise).  A file that is not a library format this knows is refused on Linux and let
through elsewhere (the cache's stamp still guards it afterwards).
"""
from __future__ import annotations

import struct
import sys

from ..files import read_regular_file

_ELF_MAGIC = b"\x7fELF"
_MACHO_MAGICS = {b"\xcf\xfa\xed\xfe": "<", b"\xfe\xed\xfa\xcf": ">"}    # 64-bit Mach-O
_PT_LOAD = 1
_LC_SEGMENT_64 = 0x19


def incomplete_library(path) -> str | None:
    """Why the file at ``path`` is not a whole shared library, or None if it is one.

    Raises
    ------
    OSError
        If it cannot be read (or is not a regular file).
    """
    data = read_regular_file(path)
    if data[:4] == _ELF_MAGIC:
        return _elf_problem(data)
    if data[:4] in _MACHO_MAGICS:
        return _macho_problem(data, _MACHO_MAGICS[data[:4]])
    if sys.platform.startswith("linux"):
        return f"it is not an ELF file ({len(data)} bytes)"
    return None


def _outside(size: int, offset: int, length: int) -> bool:
    return offset < 0 or length < 0 or offset + length > size


def _elf_problem(data: bytes) -> str | None:
    size = len(data)
    if size < 64 or data[4] not in (1, 2) or data[5] not in (1, 2):
        return f"its ELF header is cut short or invalid ({size} bytes)"
    wide, order = data[4] == 2, "<" if data[5] == 1 else ">"
    if wide:
        phoff, shoff = struct.unpack_from(order + "QQ", data, 32)
        phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", data, 54)
        layout, fields = order + "IIQQQQQQ", (2, 5)          # p_offset, p_filesz
    else:
        phoff, shoff = struct.unpack_from(order + "II", data, 28)
        phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", data, 42)
        layout, fields = order + "IIIIIIII", (1, 4)          # p_offset, p_filesz
    if _outside(size, phoff, phentsize * phnum) or _outside(size, shoff, shentsize * shnum):
        return f"its header tables reach past its end ({size} bytes): it is truncated"
    if phentsize < struct.calcsize(layout) and phnum:
        return "its program headers are invalid"
    for index in range(phnum):
        header = struct.unpack_from(layout, data, phoff + index * phentsize)
        if header[0] == _PT_LOAD and _outside(size, header[fields[0]], header[fields[1]]):
            return (f"a loadable segment reaches past its end ({size} bytes): it is "
                    "truncated")
    return None


def _macho_problem(data: bytes, order: str) -> str | None:
    size = len(data)
    if size < 32:
        return f"its Mach-O header is cut short ({size} bytes)"
    commands, command_bytes = struct.unpack_from(order + "II", data, 16)
    if _outside(size, 32, command_bytes):
        return f"its load commands reach past its end ({size} bytes): it is truncated"
    offset = 32
    for _ in range(commands):
        if _outside(size, offset, 8):
            return "its load commands are cut short"
        command, length = struct.unpack_from(order + "II", data, offset)
        if length < 8:
            return "its load commands are invalid"
        if command == _LC_SEGMENT_64:
            if _outside(size, offset, 72):
                return "a segment command is cut short"
            file_offset, file_size = struct.unpack_from(order + "QQ", data, offset + 40)
            if _outside(size, file_offset, file_size):
                return f"a segment reaches past its end ({size} bytes): it is truncated"
        offset += length
    return None
