"""The walk in progress, as the overlay draws it: set by the walk operator while it runs."""

walking = {"cells": None, "cell": -1, "z": None}
