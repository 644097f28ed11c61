"""Per-object input-validation policy (``strict``)."""

from __future__ import annotations


class ValidationPolicy:
    """Mixin: ``strict=True`` scans every call's inputs for NaN/inf (inside the compiled
    kernel, where it costs a comparison per value); ``strict=False`` scans only the first
    call, for hot loops whose inputs are known to be finite. Shapes and dtypes are always
    checked: a wrong input never reaches the compiled code."""

    strict: bool = True
    _validated: bool = False

    def _should_check(self) -> bool:
        if self.strict or not self._validated:
            self._validated = True
            return True
        return False
