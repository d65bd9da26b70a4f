"""Sub-commands of ``vkc-up``: one module per command, each with ``register(subparsers)``.

Shared argument helpers live in :mod:`vkc_up.commands._common`.
"""
