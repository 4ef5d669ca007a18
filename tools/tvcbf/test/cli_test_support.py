"""Shared pieces of the `tvcbf` command-line tests in this directory (they
run as scripts, so this directory is on sys.path)."""

import os
import tempfile
import unittest


class TempDirTestCase(unittest.TestCase):
    """A test case with a fresh temporary directory per test, removed after
    it; out(name) is a path inside it."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def out(self, name):
        return os.path.join(self.tmp.name, name)
