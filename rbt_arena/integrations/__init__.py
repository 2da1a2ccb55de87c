"""RBT in other frameworks' own game APIs.

- :mod:`rbt_arena.integrations.openspiel`: the pyspiel game ``python_rbt`` (importing it registers it).
"""
