"""``grasp view``'s page: what it shows (``scene``) and the self-contained HTML (``page``)."""
