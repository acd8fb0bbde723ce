"""The seed scenarios of ``taskkb demo``: one module each, with ``TITLE`` and
``run(kb, say, output)`` (``say(text)`` prints and records a line of the report; ``output`` is
the report folder for pictures). Modules run in name order, each on the same fresh KB."""
