def run_comparison(runs):
    return None


def campaign_comparison(results, names):
    return None
