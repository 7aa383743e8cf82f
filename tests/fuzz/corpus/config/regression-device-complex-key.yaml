#ig

devices:
- t(§66 .,§3.4.1):
  - t$$$&$$(§3.3, =.8.1):
# codnievice s:
  []