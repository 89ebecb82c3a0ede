"""The check that keeps numba's cache of a compiled loop in step with the kernels it calls.

numba keys the cache of an ``@njit(cache=True)`` function on its own file only, so an edit of a
compiled callee in another module is not seen by a cached caller. Each such callee module has a
``VERSION`` that is bumped on any change of its compiled functions; each caller states the
versions it was compiled against, and refuses to import when one has moved on (the statement is
then updated with the edit, which also changes the caller's file and so its cache key).
"""

from types import ModuleType

__all__ = ['check_callee_versions']


def check_callee_versions(caller: str, expected: tuple[tuple[ModuleType, int], ...]) -> None:
    """ImportError naming ``caller`` if a callee module's ``VERSION`` is not the one expected."""
    for module, version in expected:
        if version != module.VERSION:
            raise ImportError(
                f'{caller}: set the VERSION of {module.__name__} here to {module.VERSION}'
            )
