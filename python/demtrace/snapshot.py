"""A snapshot's bytes decoded into numpy arrays: the format that
src/trace/snapshot.h defines (docs/trace-schema.md, "snapshots").

One zstd frame holding a 96-byte header, 15 arrays of n doubles (px ... tz;
byte-shuffled with flag 4: byte 0 of every double, then byte 1, ...) and
the live contacts as canonical records (src/trace/canonical.h). Like the C
reader, this one refuses what it does not understand: another magic or
version, unknown flags, a size that does not add up, and (with Debian's
python3-xxhash) a header or body whose XXH3-64 checksum differs.
tests/cli/test_python.py holds the decoding to `demtrace export` on every
snapshot of the golden traces, and to the steps' group hashes.
"""
import struct

import numpy as np
import zstandard

try:
    import xxhash
except ImportError:  # the checksums are then not verified; Snapshot.verified says so
    xxhash = None

MAGIC = b"demtsnap"
VERSION = 1
HEADER_SIZE = 96
FLAG_ROLLING, FLAG_EEPA, FLAG_SHUFFLED = 1, 2, 4
WALL_FLAG = 0x80000000
ARRAYS = ("px", "py", "pz", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz")
# offset 8 to 95 (snapshot.h): version, flags, step, six counts, three
# statistics, the scene fingerprint, the body's and the header's checksums
HEADER = struct.Struct("<IIQIIIIII QQQ QQQ")
HEADER_FIELDS = ("version", "flags", "step", "particles", "walls", "record_size", "pair_contacts",
                 "wall_contacts", "arrays", "neighbour_builds", "normal_clamps", "coulomb_slides",
                 "fingerprint", "body_hash", "header_hash")


class SnapshotError(ValueError):
    """A blob that is not a snapshot this reader understands."""


def contact_dtype(flags):
    """The canonical contact record: ids, the tangential spring, then the
    rolling moment with rolling resistance, then the EEPA history with EEPA."""
    fields = [("i", "<u4"), ("j", "<u4"), ("spring", "<f8", (3,))]
    if flags & FLAG_ROLLING:
        fields.append(("rolling", "<f8", (3,)))
    if flags & FLAG_EEPA:
        fields += [("delta_e", "<f8"), ("delta_p_m", "<f8"), ("delta_prev", "<f8"), ("f_min", "<f8"),
                   ("k_a", "<f8"), ("branch", "<i4"), ("pad", "<u4")]
    return np.dtype(fields)


class Snapshot:
    """One state. Arrays of shape (n, 3), particle-id order: positions (m),
    velocities (m/s), omega (rad/s), forces (N: the last force evaluation's
    total, gravity included), torques (N m). pair_contacts: records with i,
    j, spring[3] (and rolling[3], the EEPA fields); wall_contacts: the same
    with j the wall index. `raw`: the uncompressed bytes, for hashing."""

    def __init__(self, blob):
        try:
            raw = zstandard.ZstdDecompressor().decompress(blob)
        except zstandard.ZstdError as e:
            raise SnapshotError(f"snapshot: not a zstd frame of a known size ({e})") from None
        if raw[:8] != MAGIC:
            raise SnapshotError("snapshot: bad magic; expected a demtrace snapshot")
        if len(raw) < HEADER_SIZE:
            raise SnapshotError(f"snapshot: truncated header: {len(raw)} bytes, expected {HEADER_SIZE}")
        header = dict(zip(HEADER_FIELDS, HEADER.unpack_from(raw, 8)))
        if header["version"] != VERSION:
            raise SnapshotError(f"snapshot: format version {header['version']}, this reader reads {VERSION}")
        self.verified = xxhash is not None
        if self.verified and xxhash.xxh3_64_intdigest(raw[:88]) != header["header_hash"]:
            raise SnapshotError("snapshot: the header is corrupt (checksum mismatch)")
        known = FLAG_ROLLING | FLAG_EEPA | FLAG_SHUFFLED
        if header["flags"] & ~known:
            raise SnapshotError(f"snapshot: unknown flags {header['flags']:#x}; this reader knows {known:#x}")
        n, flags = header["particles"], header["flags"]
        records = contact_dtype(flags)
        if header["arrays"] != len(ARRAYS) or header["record_size"] != records.itemsize:
            raise SnapshotError(f"snapshot: {header['arrays']} arrays and {header['record_size']}-byte "
                                f"contacts, this reader expects {len(ARRAYS)} and {records.itemsize}")
        contacts = header["pair_contacts"] + header["wall_contacts"]
        expected = HEADER_SIZE + len(ARRAYS) * 8 * n + contacts * records.itemsize
        if len(raw) != expected:
            raise SnapshotError(f"snapshot: {len(raw)} bytes, expected {expected}")
        if self.verified and xxhash.xxh3_64_intdigest(raw[HEADER_SIZE:]) != header["body_hash"]:
            raise SnapshotError("snapshot: the body is corrupt (checksum mismatch)")
        self.raw, self.header = raw, header
        self.step, self.flags = header["step"], flags
        self.rolling, self.eepa = bool(flags & FLAG_ROLLING), bool(flags & FLAG_EEPA)
        body = np.frombuffer(raw, np.uint8, len(ARRAYS) * 8 * n, HEADER_SIZE).reshape(len(ARRAYS), 8 * n)
        if flags & FLAG_SHUFFLED:  # plane b holds byte b of each double
            body = body.reshape(len(ARRAYS), 8, n).transpose(0, 2, 1).reshape(len(ARRAYS), 8 * n)
        arrays = np.ascontiguousarray(body).view("<f8")
        self.arrays = dict(zip(ARRAYS, arrays))
        columns = lambda names: np.stack([self.arrays[a] for a in names], axis=1)  # noqa: E731
        self.positions = columns(("px", "py", "pz"))
        self.velocities = columns(("vx", "vy", "vz"))
        self.omega = columns(("wx", "wy", "wz"))
        self.forces = columns(("fx", "fy", "fz"))
        self.torques = columns(("tx", "ty", "tz"))
        table = np.frombuffer(raw, records, contacts, HEADER_SIZE + len(ARRAYS) * 8 * n)
        self.pair_contacts = table[:header["pair_contacts"]].copy()
        self.wall_contacts = table[header["pair_contacts"]:].copy()
        if np.any(self.wall_contacts["j"] & WALL_FLAG == 0) or np.any(self.pair_contacts["j"] & WALL_FLAG):
            raise SnapshotError("snapshot: a contact's wall flag disagrees with its place; the snapshot is corrupt")
        self.wall_contacts["j"] &= ~np.uint32(WALL_FLAG)
        self.stats = {k: header[k] for k in ("neighbour_builds", "normal_clamps", "coulomb_slides")}

    def contact_bytes(self):
        """The contacts group's canonical bytes (the steps' contacts_hash hashes them by id blocks: src/trace/canonical.h)."""
        start = HEADER_SIZE + len(ARRAYS) * 8 * self.header["particles"]
        return self.raw[start:]

    def __repr__(self):
        return (f"<Snapshot step {self.step}: {self.header['particles']} particles, "
                f"{len(self.pair_contacts)} particle and {len(self.wall_contacts)} wall contacts>")
