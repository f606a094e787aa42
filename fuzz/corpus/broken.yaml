name: broken
order: two
