def monte_carlo(*a, **k):
    raise NotImplementedError
