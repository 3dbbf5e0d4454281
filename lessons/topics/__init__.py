"""The lessons, one module (or package, when it has private helpers) each.

Each defines ``LESSON``, a :class:`lessons.framework.Lesson` subclass; :mod:`lessons.catalog`
lists them in the recommended order.
"""
