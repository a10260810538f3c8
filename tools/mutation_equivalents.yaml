# Equivalent mutants of tools/mutation.py: mutants that compute the same thing as the code, so no
# test can kill them. One entry each: the module, the mutated function, the changed line before
# and after (as `mutmut show` prints them, stripped) and why the two are the same.
[]
