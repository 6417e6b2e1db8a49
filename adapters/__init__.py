"""Goal-modality adapters; importing this package registers the built-ins (image, gps, command)."""

from vint_adapt.adapters import command, gps, image  # noqa: F401  (registration side effect)
