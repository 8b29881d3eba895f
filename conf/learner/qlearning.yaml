# Tabular Q-learning over skills (paper Sec. 4.4), budgeted in episodes (train.episodes).
name: qlearning
alpha: 0.5            # learning rate of the table
gamma: 0.95           # per primitive step; an option of k steps discounts by gamma**k
temperature: 0.1      # behaviour policy softmax(Q / temperature + lambda * p_CS)
state_key: state      # the observation array that indexes the table
