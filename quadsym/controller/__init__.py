"""The law as a stateful component: :class:`Controller` (Python) and its twin :class:`CController`
(the compiled C export, one step at a time), for flight stacks and other simulators.

May import common … export (rank 5, the rank of ``missions``); heavy modules only inside functions.
"""
