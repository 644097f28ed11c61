"""Per-object input-validation policy (``strict``)."""

from __future__ import annotations


class ValidationPolicy:
    """Mixin: ``strict=True`` scans every call's inputs for NaN/inf (inside the compiled
    kernel, where it costs a comparison per value); ``strict=False`` scans calls until one
    has passed the scan, then stops, for hot loops whose inputs are known to be finite.
    Shapes and dtypes are always checked: a wrong input never reaches the compiled code.

    Wrappers read :meth:`_should_check` before the kernel and call :meth:`_passed` after it
    returned without raising (so a rejected first call does not switch the scan off).
    """

    strict: bool = True
    _validated: bool = False

    def _should_check(self) -> bool:
        return self.strict or not self._validated

    def _passed(self) -> None:
        self._validated = True
