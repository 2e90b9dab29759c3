"""Key files checked as OpenSSH checks a private key's path
(cdi_tools.auth.load_key_file, docs/reference/safety.md): each refusal
names the path and the rule."""

import os
import shutil
import tempfile
import unittest

from cdi_tools import auth


class KeyFilePaths(unittest.TestCase):
    def setUp(self) -> None:
        self.dir = tempfile.mkdtemp(prefix="cdi-auth-paths-")  # 0700 under root's sticky /tmp
        self.addCleanup(self.remove_dir)
        self.key = auth.write_key_file(os.path.join(self.dir, "bus.key"))

    def remove_dir(self) -> None:
        """Removes the test's folder whatever modes a test left on it."""
        for root, dirs, _ in os.walk(self.dir):
            for d in dirs:
                if not os.path.islink(os.path.join(root, d)):
                    os.chmod(os.path.join(root, d), 0o700)
        os.chmod(self.dir, 0o700)
        shutil.rmtree(self.dir)

    def refusal(self, path: str) -> str:
        with self.assertRaises(auth.KeyFileError) as e:
            auth.load_key_file(path)
        return str(e.exception)

    def test_a_private_folder_under_a_sticky_one_is_read(self) -> None:
        self.assertEqual(auth.load_key_file(self.key).current_id, 1)

    def test_a_writable_directory_on_the_path_is_refused(self) -> None:
        for mode in (0o777, 0o770, 0o1777):
            os.chmod(self.dir, mode)
            e = self.refusal(self.key)
            self.assertIn(f"key file {self.key}: directory {self.dir} (which holds the key file", e)
            self.assertIn(f"has mode {mode:04o}: group or others may write there", e)
        os.chmod(self.dir, 0o700)
        inner = os.path.join(self.dir, "inner")
        os.mkdir(inner, 0o700)
        key = auth.write_key_file(os.path.join(inner, "bus.key"))
        os.chmod(self.dir, 0o777)  # above the key's own directory, not sticky
        self.assertIn(f"directory {self.dir} has mode 0777", self.refusal(key))
        os.chmod(self.dir, 0o1777)
        if os.geteuid() == 0:  # root's and sticky, as /tmp
            auth.load_key_file(key)
        os.chmod(self.dir, 0o700)

    def test_a_symbolic_link_in_a_writable_directory_is_refused(self) -> None:
        open_dir = os.path.join(self.dir, "open")
        os.mkdir(open_dir)
        os.chmod(open_dir, 0o777)
        link = os.path.join(open_dir, "link.key")
        os.symlink(self.key, link)
        self.assertIn(f"directory {open_dir} (which holds the symbolic link {link})", self.refusal(link))
        # A link in a private folder to a key in a writable one: the target's directory fails.
        target = os.path.join(open_dir, "target.key")
        auth.write_key_file(target)
        back = os.path.join(self.dir, "back.key")
        os.symlink(target, back)
        self.assertIn(f"(which holds the key file {target})", self.refusal(back))
        os.chmod(open_dir, 0o700)
        auth.load_key_file(back)

    @unittest.skipUnless(os.geteuid() == 0, "chown to another user needs root")
    def test_a_key_of_another_user_is_refused(self) -> None:
        os.chown(self.key, 4242, 4242)
        self.assertIn("belongs to uid 4242; expected a key file of the running user", self.refusal(self.key))

    def test_keys_that_are_not_random_are_refused(self) -> None:
        for i, key in enumerate((bytes(32), b"\xaa" * 32, bytes(range(8)) * 4)):
            path = auth.write_key_file(os.path.join(self.dir, f"weak{i}.key"), key=key)
            e = self.refusal(path)
            self.assertIn(f"key file {path}: line 2: a key of {len(set(key))} distinct byte values", e)
            self.assertIn("not a random key", e)
        ring = auth.KeyRing(2, os.urandom(32), 1, bytes(32))
        path = auth.write_keys(os.path.join(self.dir, "weak_previous.key"), ring)
        self.assertIn("line 3: a key of 1 distinct byte values", self.refusal(path))


if __name__ == "__main__":
    unittest.main()
