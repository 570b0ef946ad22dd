"""stub"""
def regime_map(): pass
