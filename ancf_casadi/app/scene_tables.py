"""What every scene table shares: the error a scene file raises (its message starts with the offending key)
and the checks of a table's keys."""

from __future__ import annotations


class SceneError(ValueError):
    """A scene file error; the message starts with the offending key."""


def check_table(data, name: str, allowed: set[str], required=frozenset()) -> dict:
    """``data`` if it is a table of ``allowed`` keys with every ``required`` one; a SceneError naming the key
    otherwise."""
    if not isinstance(data, dict):
        raise SceneError(f"{name}: must be a table")
    for k in data:
        if k not in allowed:
            raise SceneError(f"{name}.{k}: unknown key; allowed: {', '.join(sorted(allowed))}")
    for k in sorted(required):
        if k not in data:
            raise SceneError(f"{name}.{k}: missing")
    return data


def under(where: str, exc: ValueError, keys: dict[str, str]) -> SceneError:
    """The library's error ``exc`` (``"param: message"``) as a SceneError under the table ``where``, the
    parameter renamed by ``keys`` to the scene's key."""
    param, sep, rest = str(exc).partition(":")
    if sep and " " not in param.strip():
        key = keys.get(param.strip(), param.strip())
        return SceneError(f"{where}.{key}:{rest}")
    return SceneError(f"{where}: {exc}")
