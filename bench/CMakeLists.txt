# bench: added with the physics
