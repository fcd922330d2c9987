"""The YADE cross-check's committed examples and speed comparison (the check itself is
:mod:`rocklab.crosscheck.yade`)."""
