from bots import Bot


class CornerBot(Bot):
    """Centre first, then corners, then edges; never a cell it knows is taken."""

    seats = ("blind", "sighted")
    ORDER = (4, 0, 2, 6, 8, 1, 3, 5, 7)

    def __init__(self, shuffle: bool = False):
        self.shuffle = shuffle

    def act(self, observation, info):
        mask = observation["action_mask"]  # 1 = not known to be occupied
        order = list(self.ORDER)
        if self.shuffle:  # self.rng is the seeded generator the bot was reset with
            self.rng.shuffle(order)
        return next(cell for cell in order if mask[cell])
