"""The errors and the warning of the objects layer (each error an ``InvalidArgumentError``,
so the CLI prints it on one line and exits with code 2).

- ``ObjectError`` (field ``"object"``): a missing, unreadable, empty or degenerate mesh, or a
  YCB name that does not exist;
- ``ContactError`` (field ``"finger i"``, ``"center"``, ``"axis"``, ``"width"``, ..): a gripper
  pose that gives no grasp, e.g. a finger whose ray misses the object;
- ``ObjectWarning`` (a ``UserWarning``): the object was loaded, but with a choice the user should
  know about (the centre of mass of a mesh that is not watertight is its convex hull's), or a
  sampler found fewer grasps than asked for.
"""

from __future__ import annotations

from ..errors import InvalidArgumentError


class ObjectError(InvalidArgumentError):
    """A bad object (``err.field == "object"``): missing or unreadable file, empty or
    degenerate mesh, NaN vertices, unknown YCB name.

    Parameters
    ----------
    message : str
        What is wrong.

    Examples
    --------
    >>> from graspq_verify import objects
    >>> err = objects.ObjectError("no YCB object named 'mug'")
    >>> err.field, isinstance(err, ValueError)
    ('object', True)
    """

    def __init__(self, message: str) -> None:
        super().__init__("object", message)


class ContactError(InvalidArgumentError):
    """A gripper pose that gives no grasp; ``err.field`` names the finger (``"finger 1"``) or
    the pose field (``"center"``, ``"axis"``, ``"width"``, ``"origins"``, ``"directions"``).

    An ``InvalidArgumentError`` (a ``ValueError``); ``parallel_jaw`` shows one raised.

    Examples
    --------
    >>> from graspq_verify import objects
    >>> err = objects.ContactError("finger 1", "its ray misses the object")
    >>> print(err)
    finger 1: its ray misses the object
    """


class ObjectWarning(UserWarning):
    """An object or sampler result that needs the user's attention (e.g. a mesh that is not
    watertight, whose centre of mass is taken from its convex hull).

    A ``UserWarning``: silence it with ``warnings.simplefilter("ignore", ObjectWarning)``
    inside ``warnings.catch_warnings()`` (see ``graspq_verify.objects.ycb``).

    Examples
    --------
    An open mesh (two triangles) has no volume: its centre of mass is its convex hull's.

    >>> import warnings
    >>> import trimesh
    >>> from graspq_verify import objects
    >>> sheet = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                         faces=[[0, 1, 2], [0, 1, 3]])
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     obj = objects.load_object(sheet)
    >>> caught[0].category.__name__, obj.center_of_mass_from
    ('ObjectWarning', 'convex hull')
    """
