"""Files the figures write (the report page, a figure's PNG), whole or not at
all, as demtrace's own files are (src/common/out_file.c): the bytes go to a
temporary file beside the path, renamed over it once complete, and every
failure removes the temporary and says what is wrong with the path the user
gave, in the same words as demtrace."""
import errno
import os


class OutFileError(Exception):
    pass


def explain(path, err):
    """Why creating or writing `path` failed with OSError `err`."""
    folder = os.path.dirname(path) or "."
    code = err.errno
    if code == errno.ENOENT and not os.path.exists(folder):
        return f"the folder {folder} does not exist"
    if code == errno.ENOTDIR:
        return f"{folder} is not a folder"
    if code in (errno.EACCES, errno.EPERM):
        return f"the folder {folder} is not writable"
    if code == errno.EROFS:
        return f"the folder {folder} is on a read-only file system"
    if code == errno.EISDIR:
        return "it is a folder"
    if code in (errno.ENOSPC, errno.EDQUOT):
        return "the disk is full"
    return err.strerror or str(err)


def write(path, data, what):
    """Write bytes `data` to `path` whole; OutFileError "PATH: cannot write
    WHAT: REASON" on failure."""
    if os.path.isdir(path):
        raise OutFileError(f"{path}: cannot write {what}: it is a folder")
    temporary = f"{path}.partial-{os.getpid()}"
    try:
        with open(temporary, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except OSError as err:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise OutFileError(f"{path}: cannot write {what}: {explain(path, err)}") from None
