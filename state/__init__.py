"""The add-on's state, shared by its operators and its interface: the stored bakes and
where they came from, what changed since, the last check's findings, the walk in progress,
the storeys of a bake and the saved viewpoints. Nothing here draws or runs an operator."""
