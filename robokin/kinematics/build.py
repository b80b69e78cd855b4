"""The one place where a Pinocchio model is built from URDF text."""

from __future__ import annotations

import pinocchio as pin

from robokin.errors import DescriptionError


def model_from_urdf(text: str, source: str | None = None) -> pin.Model:
    """Build the Pinocchio model of a URDF document.

    Args:
        text: The URDF XML text.
        source: Where it came from (file or catalog name), for error messages.

    Raises:
        DescriptionError: Pinocchio cannot read the URDF.

    """
    try:
        return pin.buildModelFromXML(text)
    except Exception as err:  # Pinocchio raises RuntimeError/ValueError on bad URDF
        raise DescriptionError(f"Pinocchio cannot read the URDF: {err}", source=source) from err


__all__ = ["model_from_urdf"]
