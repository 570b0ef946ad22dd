"""stub"""
def basins(): pass
