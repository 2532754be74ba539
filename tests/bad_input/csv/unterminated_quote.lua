-- input: unterminated_quote.csv
-- class: data.load
-- expect: unterminated_quote.csv:1:1
-- expect: closing '"'
data.load("unterminated_quote.csv")
