"""Task specifications; importing this package registers the built-ins (image, position, routing)."""

from vint_adapt.tasks import image, position, routing  # noqa: F401  (registration side effect)
from vint_adapt.tasks.base import GoalContext, TaskSpec

__all__ = ["GoalContext", "TaskSpec"]
