# server: the library target is defined here once it has sources.
