"""INSTRUCTOR.md's generated tables (exercises and points, lesson sizes, answer key) are current."""
import subprocess
import sys

from paths import REPO


def run(*args):
    return subprocess.run([sys.executable, str(REPO / "tools" / "instructor.py"), "--check", *args],
                          capture_output=True, text=True)


def test_the_guide_is_current_on_the_default_data():
    proc = run()
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_the_answer_key_is_current_on_the_course_data(course_root):
    proc = run("--data", str(course_root))
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_the_readme_gives_the_instructors_commands():
    text = (REPO / "README.md").read_text()
    assert "## For instructors" in text and "INSTRUCTOR.md" in text
    assert "assignments build --out" in text and "assignments grade" in text
