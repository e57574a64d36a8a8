"""List-like views of a scene's meshes, lights and materials.

An item is looked up by its index at each use, so that ``scene.lights[0].radiance = (2, 2, 2)``
edits the scene, and an item kept while the list grows stays valid (it refers to a place, as a
list index does).
"""

from collections.abc import MutableSequence


class Item:
    """One element of a scene's list, by place: attributes read and write the element there."""

    __slots__ = ("_items", "_index")

    def __init__(self, items, index):
        object.__setattr__(self, "_items", items)
        object.__setattr__(self, "_index", index)

    def _element(self):
        return self._items._get(self._index)

    def __getattr__(self, name):
        return getattr(self._element(), name)

    def __setattr__(self, name, value):
        setattr(self._element(), name, value)

    @property
    def __class__(self):  # isinstance(scene.lights[0], penumbra.RectLight) holds
        return type(self._element())

    def __dir__(self):
        return dir(self._element())

    def __repr__(self):
        return repr(self._element())


class Items(MutableSequence):
    """A scene's meshes, lights or materials: index, iterate, assign, append, insert, delete."""

    def __init__(self, scene, name):
        self._scene = scene
        self._name = name

    def _call(self, what, *args):
        return getattr(self._scene, what.format(self._name))(*args)

    def _get(self, index):
        return self._call("_{}", index)

    def _place(self, index):
        n = len(self)
        i = index + n if index < 0 else index
        if not 0 <= i < n:
            raise IndexError(f"{self._name} index {index} out of range (the list holds {n})")
        return i

    def __len__(self):
        return self._call("_{}_count")

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [Item(self, i) for i in range(len(self))[index]]
        return Item(self, self._place(index))

    def __setitem__(self, index, value):
        if isinstance(index, slice):
            raise TypeError("assign items one at a time")
        self._call("_set_{}", self._place(index), _element_of(value))

    def __delitem__(self, index):
        if isinstance(index, slice):
            for i in sorted(range(len(self))[index], reverse=True):
                self._call("_remove_{}", i)
            return
        self._call("_remove_{}", self._place(index))

    def insert(self, index, value):
        self._call("_insert_{}", index, _element_of(value))

    def __repr__(self):
        return "[" + ", ".join(repr(item) for item in self) + "]"


def _element_of(value):
    return value._element() if type(value) is Item else value
